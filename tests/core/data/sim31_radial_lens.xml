<?xml version="1.0" encoding="UTF-8"?>
<!-- hmanager robot configuration; format: docs/config.md -->
<hmanager-config version="4" robot="sim-31">
    <camera name="top">
        <lens rms_px="0.2448409307637064" views="139">
            <intrinsics width_px="640" height_px="480" fx_px="599.1348562606318" fy_px="585.005668226158" u0_px="317.39285792296903" v0_px="243.64825505327056" fx_std_px="0.478420704659899" fy_std_px="0.8894857034738625" u0_std_px="0.3183544411613152" v0_std_px="0.3923606990170615"/>
            <distortion model="per-axis-radial" k1u="-0.0510159046971443" k2u="0.05761685871632048" k3u="0.06145593967227747" k1v="-0.06148306011314047" k2v="-0.025274809426146315" k3v="0.010118393848246782" k1u_std="0.004216609256681056" k2u_std="0.01424000766806121" k3u_std="0.04717785581574648" k1v_std="0.0007006107045339523" k2v_std="0.002651870559585338" k3v_std="0.010360526451875384"/>
        </lens>
    </camera>
    <camera name="bottom">
        <lens rms_px="0.19880468396119805" views="190">
            <intrinsics width_px="640" height_px="480" fx_px="608.8132689154031" fy_px="613.2366817382522" u0_px="322.6848093674605" v0_px="234.0541799713356" fx_std_px="0.2884421103646667" fy_std_px="0.7084389436131114" u0_std_px="0.3447998282878038" v0_std_px="0.22594326310490867"/>
            <distortion model="per-axis-radial" k1u="-0.12861798383911122" k2u="-0.010514111429102427" k3u="-0.034245523042059065" k1v="-0.15820846817859846" k2v="0.026971774893092933" k3v="-0.017760425003189993" k1u_std="0.001648195900148538" k2u_std="0.004757608349369334" k3u_std="0.012863018075466689" k1v_std="0.0007354588823798489" k2v_std="0.0025779989454837423" k3v_std="0.007631749140039273"/>
        </lens>
    </camera>
    <provenance fit="intrinsic" tool_version="0.1.0" date_utc="2026-12-25T02:22:28Z">
        <imageset sha256="8fad73fb16359532b4601501380c7ef5739f22d49f162e269c9509612f5a4d4d"/>
        <imageset sha256="ba8c41781a265116b7e7044d557faa997c370a3b481a622aa4896c54abc0dd80"/>
        <figure name="bottom_arm_rms_px" value="0.06619658865631899"/>
        <figure name="bottom_cv_rms_px" value="0.07369050828396624"/>
        <figure name="bottom_rms_px" value="0.19880468396119805"/>
        <figure name="bottom_views" value="190"/>
        <figure name="top_arm_rms_px" value="0.06708191876547849"/>
        <figure name="top_cv_rms_px" value="0.07796216221333002"/>
        <figure name="top_rms_px" value="0.2448409307637064"/>
        <figure name="top_views" value="139"/>
    </provenance>
</hmanager-config>

# simulate -> info on every plan, --help of each command, and one-line errors on bad input,
# exactly as a user types them. Variables: CLI, WORK, SOURCE_DIR.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

include(${CMAKE_CURRENT_LIST_DIR}/cli_test_lib.cmake)

# Help of every command.
run(TRUE ${CLI} --help)
foreach(cmd simulate info evaluate)
    run(TRUE ${CLI} ${cmd} --help)
    string(FIND "${last_out}" "Usage: hmanager-cli ${cmd}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "${cmd} --help does not show its usage:\n${last_out}")
    endif()
endforeach()

# Every plan: simulate from a random truth, then info validates the set.
foreach(plan pitch-sweep offset radial-sweep colour validation)
    set(dir "${WORK}/${plan}")
    run(TRUE ${CLI} simulate --random-truth 4 --plan ${plan} --out ${dir} --seed 9 --quiet)
    if(NOT EXISTS "${dir}/manifest.xml" OR NOT EXISTS "${dir}/truth.xml")
        message(FATAL_ERROR "simulate ${plan} wrote no manifest.xml / truth.xml")
    endif()
    run(TRUE ${CLI} info ${dir} --json)
    string(JSON valid GET "${last_out}" valid)
    string(JSON frames GET "${last_out}" frames)
    string(JSON truth GET "${last_out}" has_truth)
    if(NOT valid OR frames LESS 5 OR NOT truth)
        message(FATAL_ERROR "info on ${plan}: valid=${valid} frames=${frames} truth=${truth}\n${last_out}")
    endif()
    run(TRUE ${CLI} info ${dir})
endforeach()

# The example truth file renders, in raw YUYV too.
run(TRUE ${CLI} simulate --truth ${SOURCE_DIR}/resources/truth-example.xml --plan offset
    --out ${WORK}/example-yuyv --format yuyv --quiet)
run(TRUE ${CLI} info ${WORK}/example-yuyv --json)
string(JSON yuyv GET "${last_out}" formats yuyv)
if(yuyv LESS 1)
    message(FATAL_ERROR "expected yuyv frames:\n${last_out}")
endif()

# Bad input: a one-line reason and a non-zero exit.
run(FALSE ${CLI} simulate --random-truth 4 --plan penalty-kick --out ${WORK}/x)
expect_one_line_error()
run(FALSE ${CLI} simulate --random-truth 4 --plan offset --out ${WORK}/offset)  # exists already
expect_one_line_error()
run(FALSE ${CLI} simulate --plan offset --out ${WORK}/y)  # no truth
expect_one_line_error()
run(FALSE ${CLI} simulate --truth ${WORK}/missing.xml --plan offset --out ${WORK}/z)
expect_one_line_error()
run(FALSE ${CLI} info ${WORK}/does-not-exist)
expect_one_line_error()
run(FALSE ${CLI} frobnicate)
expect_one_line_error()

# The extrinsic chain from the command line: fit on the sweep and offset frames, validate the
# configuration against the schema, evaluate on the held-out validation set.
run(TRUE ${CLI} fit extrinsic ${WORK}/pitch-sweep ${WORK}/offset --out ${WORK}/config.xml --json --quiet)
foreach(key pitch_bias_deg offset_pitch_deg offset_yaw_deg form degree rms_residual_mm outliers)
    string(JSON value ERROR_VARIABLE missing GET "${last_out}" ${key})
    if(missing)
        message(FATAL_ERROR "fit extrinsic --json lacks ${key}:\n${last_out}")
    endif()
endforeach()
string(JSON px GET "${last_out}" placement x_mm)
# Each angle correction's largest standard error over its range: positive, and no larger than a
# few tenths of a degree for a sweep like this one.
foreach(cam bottom top)
    string(JSON sd ERROR_VARIABLE missing GET "${last_out}" profiles ${cam}_angle_correction std_max_deg)
    string(JSON sd_at ERROR_VARIABLE missing_at GET "${last_out}" profiles ${cam}_angle_correction std_max_at_deg)
    if(missing OR missing_at OR NOT sd GREATER 0.0 OR sd GREATER 0.5)
        message(FATAL_ERROR "fit extrinsic --json: ${cam} std_max_deg '${sd}' at '${sd_at}'\n${last_out}")
    endif()
    if(sd_at LESS -40.0 OR sd_at GREATER 32.0)
        message(FATAL_ERROR "fit extrinsic --json: ${cam} std_max_at_deg ${sd_at} outside the head's pitch range")
    endif()
endforeach()
# The cameras' mount roll (both) and yaw (the top's, relative to the bottom's), each with its
# standard error: a mount is off by a degree or two at most, but through the nominal lens (no
# intrinsic calibration here) they take up the lens's errors too, so only the fit's own bound
# of 6 degrees is asserted (robot 4's top yaw comes out at 3.0 degrees).
foreach(field bottom:roll_deg bottom:roll_std_deg top:roll_deg top:roll_std_deg top:yaw_deg top:yaw_std_deg)
    string(REPLACE ":" ";" path "${field}")
    list(GET path 0 cam)
    list(GET path 1 key)
    string(JSON v ERROR_VARIABLE missing GET "${last_out}" camera_mounts ${cam} ${key})
    if(missing OR v GREATER 6.0 OR v LESS -6.0)
        message(FATAL_ERROR "fit extrinsic --json: camera_mounts ${field} '${v}'\n${last_out}")
    endif()
endforeach()
# On a simulated set the truth check says how far each roll is from the hidden truth. With the
# nominal lens (no intrinsic calibration here) the roll takes up the lens's errors, so it is
# reported but not written into the configuration.
# Beside each profile's error, the image centre's ray error (lens and profile together) and the
# lens's own part of it; beside the offset's, what a perfect loop would find through the lenses.
foreach(key bottom_mount_roll_error_deg top_mount_roll_error_deg bottom_centre_ray_max_error_deg
        top_centre_ray_max_error_deg bottom_lens_centre_pitch_error_deg top_lens_centre_pitch_error_deg
        offset_pitch_error_through_lens_deg offset_yaw_error_through_lens_deg top_mount_yaw_error_deg
        bottom_mount_roll_z top_mount_roll_z top_mount_yaw_z bottom_profile_max_z top_profile_max_z)
    string(JSON err ERROR_VARIABLE missing GET "${last_out}" truth_check ${key})
    if(missing)
        message(FATAL_ERROR "fit extrinsic --json: no truth_check ${key}\n${last_out}")
    endif()
endforeach()
file(READ ${WORK}/config.xml config_text)
if(config_text MATCHES "<mount")
    message(FATAL_ERROR "a fit with the nominal lens wrote a mount roll:\n${config_text}")
endif()
string(JSON sd GET "${last_out}" camera_mounts top yaw_std_deg)
if(NOT sd GREATER 0.0)
    message(FATAL_ERROR "fit extrinsic --json: camera_mounts top yaw_std_deg ${sd}")
endif()
if(XMLLINT)
    run(TRUE ${XMLLINT} --noout --schema ${SOURCE_DIR}/resources/hmanager-config.xsd ${WORK}/config.xml)
endif()
run(TRUE ${CLI} evaluate ${WORK}/validation --config ${WORK}/config.xml --json)
string(JSON adj_mean GET "${last_out}" adjusted_mean_pct)
string(JSON adj_max GET "${last_out}" adjusted_max_pct)
string(JSON raw_mean GET "${last_out}" raw_mean_pct)
string(JSON nbins LENGTH "${last_out}" bins)
# Without a lens calibration the nominal pinhole is used, so the per-sample bound is looser than
# the 5 % the extrinsic issue asks for after an intrinsic calibration (tests/core/test_extrinsic).
if(adj_mean GREATER 2.0 OR adj_max GREATER 10.0 OR NOT raw_mean GREATER adj_mean OR nbins LESS 5)
    message(FATAL_ERROR "evaluate: adjusted mean ${adj_mean} % max ${adj_max} %, raw mean ${raw_mean} %, ${nbins} bins\n${last_out}")
endif()
run(TRUE ${CLI} evaluate ${WORK}/validation --config ${WORK}/config.xml)
run(FALSE ${CLI} evaluate ${WORK}/pitch-sweep --config ${WORK}/config.xml)  # no measured placement
expect_one_line_error()
run(FALSE ${CLI} fit extrinsic ${WORK}/colour --out ${WORK}/c2.xml)  # no pitch sweep
expect_one_line_error()

# A corrupt frame makes info fail and name the frame.
file(GLOB frames "${WORK}/pitch-sweep/frames/*.png")
list(GET frames 0 victim)
file(WRITE "${victim}" "not a png")
run(FALSE ${CLI} info ${WORK}/pitch-sweep)
get_filename_component(victim_name "${victim}" NAME)
string(FIND "${last_err}" "${victim_name}" at)
if(at EQUAL -1)
    message(FATAL_ERROR "info did not name the corrupt frame ${victim_name}:\n${last_err}")
endif()
message(STATUS "simulate/info CLI checks passed")

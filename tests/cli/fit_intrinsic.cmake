# simulate (radial-sweep) -> fit intrinsic --json on the bottom camera, checked against the truth
# beside the set (issue 4's target: distortion-field RMS <= 0.3 px), the JSON keys the issue asks
# for, the OpenCV export read back for its keys, and clear errors for sets that cannot calibrate.
# Variables: CLI, WORK.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

include(${CMAKE_CURRENT_LIST_DIR}/cli_test_lib.cmake)

set(set_dir "${WORK}/radial")
run(TRUE ${CLI} simulate --random-truth 5 --plan radial-sweep --out ${set_dir} --seed 3 --quiet)
run(TRUE ${CLI} fit intrinsic ${set_dir} --camera bottom --out ${WORK}/lens.xml
    --export-opencv ${WORK}/lens.yml --json)
set(json "${last_out}")
foreach(key model k_u k_v fx fy u0 v0 rms_px views coverage distortion_field_rms_px)
    string(JSON value ERROR_VARIABLE missing GET "${json}" ${key})
    if(missing)
        message(FATAL_ERROR "fit intrinsic --json lacks ${key}:\n${json}")
    endif()
endforeach()
string(JSON model GET "${json}" model)
if(model STREQUAL "per-axis-radial")
    foreach(axis k_u k_v)
        string(JSON n LENGTH "${json}" ${axis})
        if(NOT n EQUAL 3)
            message(FATAL_ERROR "${axis} has ${n} terms, the paper model has three per axis:\n${json}")
        endif()
    endforeach()
endif()
# Standard errors: the jackknife ones and the textbook (iid) ones beside them, each per term and at
# most the jackknife's (the jackknife's are at least the textbook ones).
foreach(pair "k_u_std;3" "k_v_std;3" "intrinsics_std;4")
    list(GET pair 0 key)
    list(GET pair 1 terms)
    foreach(k ${key} ${key}_iid)
        string(JSON n ERROR_VARIABLE missing LENGTH "${json}" ${k})
        if(missing OR NOT n EQUAL terms)
            message(FATAL_ERROR "fit intrinsic --json: ${k} should hold ${terms} standard errors:\n${json}")
        endif()
    endforeach()
    math(EXPR last "${terms} - 1")
    foreach(i RANGE ${last})
        string(JSON s GET "${json}" ${key} ${i})
        string(JSON s_iid GET "${json}" ${key}_iid ${i})
        if(NOT s_iid GREATER 0 OR s_iid GREATER s)
            message(FATAL_ERROR "${key}_iid[${i}] = ${s_iid}, ${key}[${i}] = ${s}: the textbook error "
                                "must be positive and at most the jackknife's\n${json}")
        endif()
    endforeach()
endforeach()
string(JSON field_rms GET "${json}" distortion_field_rms_px)
string(JSON views GET "${json}" views)
string(JSON coverage GET "${json}" coverage)
string(JSON camera GET "${json}" camera)
if(NOT camera STREQUAL "bottom" OR field_rms GREATER 0.3 OR views LESS 20 OR coverage LESS 0.5)
    message(FATAL_ERROR "fit intrinsic: camera ${camera}, distortion-field RMS ${field_rms} px "
                        "(target <= 0.3), ${views} views, coverage ${coverage}\n${json}")
endif()
message(STATUS "fit intrinsic: ${model}, distortion-field RMS ${field_rms} px over the image, ${views} views")

# The OpenCV FileStorage file: its keys, a 3x3 camera matrix and five coefficients.
if(NOT EXISTS "${WORK}/lens.yml")
    message(FATAL_ERROR "--export-opencv wrote no ${WORK}/lens.yml")
endif()
file(READ "${WORK}/lens.yml" yml)
foreach(key "%YAML" "camera_matrix: !!opencv-matrix" "distortion_coefficients: !!opencv-matrix"
        "image_width: 640" "image_height: 480" "brown_approximation_rms_px")
    string(FIND "${yml}" "${key}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "lens.yml lacks '${key}':\n${yml}")
    endif()
endforeach()
string(REGEX MATCH "camera_matrix: !!opencv-matrix[^}]*rows: 3[^}]*cols: 3" k "${yml}")
string(REGEX MATCH "distortion_coefficients: !!opencv-matrix[^}]*cols: 5" d "${yml}")
if(k STREQUAL "" OR d STREQUAL "")
    message(FATAL_ERROR "lens.yml: camera_matrix must be 3x3 and distortion_coefficients 1x5:\n${yml}")
endif()

# Too few views: a copy of the set's manifest with the first five frames only.
file(READ "${set_dir}/manifest.xml" manifest)
string(REGEX MATCHALL "<frame [^>]*>[^<]*<placement [^>]*/>[^<]*</frame>" frames "${manifest}")
list(LENGTH frames n)
if(n LESS 20)
    message(FATAL_ERROR "could not read the frames of ${set_dir}/manifest.xml (${n})")
endif()
string(REGEX MATCH "^[^\n]*\n[^\n]*\n" head "${manifest}")
list(SUBLIST frames 0 5 few)
string(JOIN "\n" few_text ${few})
set(few_dir "${WORK}/few")
file(MAKE_DIRECTORY "${few_dir}")
file(COPY "${set_dir}/frames" DESTINATION "${few_dir}")
file(WRITE "${few_dir}/manifest.xml" "${head}${few_text}\n</imageset>\n")
run(FALSE ${CLI} fit intrinsic ${few_dir} --out ${WORK}/few.xml --quiet)
expect_error_mentioning("views of the L corner, at least")

# No radial sweep of the asked camera, and a bad --camera.
run(FALSE ${CLI} fit intrinsic ${few_dir} --camera top --out ${WORK}/few.xml --quiet)
expect_error_mentioning("top camera")
run(FALSE ${CLI} fit intrinsic ${few_dir} --camera left --out ${WORK}/few.xml --quiet)
expect_error_mentioning("--camera")
# A second radial sweep of the same robot from another spot (simulate --placement; the plan faces
# the nearest L corner there, the field corner beside the own goal): fit intrinsic takes both sets
# together, one sweep each, and the top camera gets the views of both.
set(second_dir "${WORK}/radial-2")
run(TRUE ${CLI} simulate --random-truth 5 --plan radial-sweep --placement=-2140,770,0
    --out ${second_dir} --seed 4 --quiet)
file(READ "${second_dir}/truth.xml" second_truth)
require_contains("${second_truth}" "x_mm=\"-2140\"" "the second set's truth (its nominal placement)")
run(TRUE ${CLI} fit intrinsic ${set_dir} --camera top --out ${WORK}/top-1.xml --json --quiet)
string(JSON views_one GET "${last_out}" views)
run(TRUE ${CLI} fit intrinsic ${set_dir} ${second_dir} --camera top --out ${WORK}/top-2.xml --json --quiet)
string(JSON views_two GET "${last_out}" views)
string(JSON field_two GET "${last_out}" distortion_field_rms_px)
if(NOT views_two GREATER views_one OR field_two GREATER 0.3)
    message(FATAL_ERROR "two radial sweeps, top camera: ${views_two} views (one sweep: ${views_one}), "
                        "distortion-field RMS ${field_two} px\n${last_out}")
endif()
message(STATUS "two sweeps, top camera: ${views_two} views (one: ${views_one}), field RMS ${field_two} px")
string(JSON sweeps_two GET "${last_out}" sweeps)
# The same two sweeps in one set, as `calibrate --radial-placement A --radial-placement B` records
# them: the frames tell their sweeps apart by the placement they record, and the fit is the one of
# the two sets.
set(both_dir "${WORK}/radial-both")
file(MAKE_DIRECTORY "${both_dir}")
file(COPY "${set_dir}/frames" DESTINATION "${both_dir}")
file(COPY "${second_dir}/frames/" DESTINATION "${both_dir}/frames-2")
file(COPY "${set_dir}/truth.xml" DESTINATION "${both_dir}")
file(READ "${second_dir}/manifest.xml" second_manifest)
string(REGEX MATCHALL "<frame [^>]*>[^<]*<placement [^>]*/>[^<]*</frame>" second_frames "${second_manifest}")
string(JOIN "\n" first_text ${frames})
string(JOIN "\n" second_text ${second_frames})
string(REPLACE "file=\"frames/" "file=\"frames-2/" second_text "${second_text}")
file(WRITE "${both_dir}/manifest.xml" "${head}${first_text}\n${second_text}\n</imageset>\n")
run(TRUE ${CLI} fit intrinsic ${both_dir} --camera top --out ${WORK}/top-both.xml --json --quiet)
string(JSON views_both GET "${last_out}" views)
string(JSON sweeps_both GET "${last_out}" sweeps)
string(JSON field_both GET "${last_out}" distortion_field_rms_px)
if(NOT sweeps_two EQUAL 2 OR NOT sweeps_both EQUAL 2 OR NOT views_both EQUAL views_two
   OR NOT field_both EQUAL field_two)
    message(FATAL_ERROR "two sweeps in one set: ${sweeps_both} sweeps, ${views_both} views, field RMS "
                        "${field_both} px; as two sets: ${sweeps_two} sweeps, ${views_two} views, "
                        "${field_two} px\n${last_out}")
endif()
# simulate renders sweeps from several spots into one set, as calibrate records them; the robot
# put down at the first spot again is a sweep of its own (A, B, A: three sweeps).
set(aba_dir "${WORK}/radial-aba")
run(TRUE ${CLI} simulate --random-truth 5 --plan radial-sweep --placement=-2140,770,0
    --placement=-1340,40,135 --placement=-2140,770,0 --out ${aba_dir} --seed 5 --quiet)
run(TRUE ${CLI} fit intrinsic ${aba_dir} --camera top --out ${WORK}/top-aba.xml --json --quiet)
string(JSON sweeps_aba GET "${last_out}" sweeps)
string(JSON views_aba GET "${last_out}" views)
string(JSON field_aba GET "${last_out}" distortion_field_rms_px)
if(NOT sweeps_aba EQUAL 3 OR NOT views_aba GREATER views_two OR field_aba GREATER 0.3)
    message(FATAL_ERROR "sweeps from A, B, A in one simulated set: ${sweeps_aba} sweeps (3 expected), "
                        "${views_aba} views (two sweeps: ${views_two}), field RMS ${field_aba} px\n${last_out}")
endif()
message(STATUS "A, B, A in one set, top camera: ${sweeps_aba} sweeps, ${views_aba} views, field RMS ${field_aba} px")
run(FALSE ${CLI} simulate --random-truth 5 --plan pitch-sweep --placement=-2140,770,0
    --placement=-1340,40,135 --out ${WORK}/bad --quiet)
expect_error_mentioning("only the radial-sweep plan")
run(FALSE ${CLI} simulate --random-truth 5 --plan radial-sweep --placement 1,2 --out ${WORK}/bad --quiet)
expect_error_mentioning("X_MM,Y_MM,HEADING_DEG")
run(FALSE ${CLI} simulate --random-truth 5 --plan radial-sweep --placement=9000,0,0 --out ${WORK}/bad --quiet)
expect_error_mentioning("off the carpet")

message(STATUS "fit intrinsic CLI checks passed")

# simulate -> info on every plan, --help of each command, and one-line errors on bad input,
# exactly as a user types them. Variables: CLI, WORK, SOURCE_DIR.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(run expect_ok)
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(expect_ok AND NOT rc EQUAL 0)
        message(FATAL_ERROR "expected success: ${ARGN}\nexit ${rc}\n${out}\n${err}")
    endif()
    if(NOT expect_ok AND rc EQUAL 0)
        message(FATAL_ERROR "expected failure: ${ARGN}\n${out}\n${err}")
    endif()
    set(last_out "${out}" PARENT_SCOPE)
    set(last_err "${err}" PARENT_SCOPE)
endfunction()

function(expect_one_line_error)
    string(STRIP "${last_err}" e)
    string(FIND "${e}" "\n" nl)
    if(e STREQUAL "" OR NOT nl EQUAL -1)
        message(FATAL_ERROR "expected a one-line reason on stderr, got:\n${last_err}")
    endif()
endfunction()

# Help of every command.
run(TRUE ${CLI} --help)
foreach(cmd simulate info)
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

# Shared by the command-line tests (cmake -P scripts): run a command as a user types it and check
# what it printed. include(${CMAKE_CURRENT_LIST_DIR}/cli_test_lib.cmake)

# run(TRUE|FALSE cmd...): the command must succeed / fail; its stdout and stderr are left in
# last_out and last_err.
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

# run_rc(N cmd...): the command must exit with status N exactly.
function(run_rc expect_rc)
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL expect_rc)
        message(FATAL_ERROR "expected exit ${expect_rc}: ${ARGN}\nexit ${rc}\n${out}\n${err}")
    endif()
    set(last_out "${out}" PARENT_SCOPE)
    set(last_err "${err}" PARENT_SCOPE)
endfunction()

# The last command's stderr is one line (a reason, not a trace).
function(expect_one_line_error)
    string(STRIP "${last_err}" e)
    string(FIND "${e}" "\n" nl)
    if(e STREQUAL "" OR NOT nl EQUAL -1)
        message(FATAL_ERROR "expected a one-line reason on stderr, got:\n${last_err}")
    endif()
endfunction()

# ... and that line mentions `text`.
function(expect_error_mentioning text)
    expect_one_line_error()
    string(FIND "${last_err}" "${text}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "expected a one-line error mentioning '${text}', got:\n${last_err}")
    endif()
endfunction()

function(require_contains text what context)
    string(FIND "${text}" "${what}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "${context}: expected '${what}' in:\n${text}")
    endif()
endfunction()

# hmanager-cli advise as a user types it: a search over the field, given placements ranked by
# their coverage, and one-line errors on bad input. Variables: CLI.
include(${CMAKE_CURRENT_LIST_DIR}/cli_test_lib.cmake)

run(TRUE ${CLI} advise --help)
string(FIND "${last_out}" "Usage: hmanager-cli advise" at)
if(at EQUAL -1)
    message(FATAL_ERROR "advise --help does not show its usage:\n${last_out}")
endif()

# Search: the requested number of placements, best first, each with a mark ahead for the offset,
# a pitch range per camera inside the head's range (the top camera, tilted 38.5 degrees less,
# needs more pitch) and the rays' and the offset's predicted standard errors, under the 0.1 deg the fit aims at.
run(TRUE ${CLI} advise --field spl2012 --count 3 --json)
string(JSON mode GET "${last_out}" mode)
string(JSON n LENGTH "${last_out}" advice)
if(NOT mode STREQUAL "search" OR NOT n EQUAL 3)
    message(FATAL_ERROR "expected 3 searched placements:\n${last_out}")
endif()
set(previous 1e9)
foreach(i 0 1 2)
    string(JSON score GET "${last_out}" advice ${i} score)
    string(JSON crossings GET "${last_out}" advice ${i} crossings)
    string(JSON blo GET "${last_out}" advice ${i} bottom_pitch min_deg)
    string(JSON bhi GET "${last_out}" advice ${i} bottom_pitch max_deg)
    string(JSON tlo GET "${last_out}" advice ${i} top_pitch min_deg)
    string(JSON mark GET "${last_out}" advice ${i} offset_mark)
    string(JSON bray GET "${last_out}" advice ${i} predicted bottom_ray_std_deg)
    string(JSON tray GET "${last_out}" advice ${i} predicted top_ray_std_deg)
    string(JSON oray GET "${last_out}" advice ${i} predicted offset_std_deg)
    set(ray ${bray})
    foreach(other ${tray} ${oray})
        if(other GREATER ray)
            set(ray ${other})
        endif()
    endforeach()
    if(score GREATER previous OR NOT ray GREATER 0 OR ray GREATER 0.1 OR NOT mark OR crossings LESS 4
       OR NOT blo LESS bhi OR NOT blo LESS tlo OR blo LESS -38.6 OR bhi GREATER 29.6)
        message(FATAL_ERROR "advice ${i}: score ${score} (previous ${previous}), rays +-${ray} deg, "
                            "mark ${mark}, ${crossings} crossings, bottom ${blo}..${bhi}, top from "
                            "${tlo}:\n${last_out}")
    endif()
    set(previous ${score})
endforeach()

# spl2012's first station carries its own offset: no second sweep is proposed. spl2020's first
# (facing the own goal from 2 m) does not: its bottom camera sees no line where the top camera
# centres the penalty mark, and a second station whose bottom camera does is proposed, in the
# table with the command that fits both.
string(JSON has_second ERROR_VARIABLE none GET "${last_out}" offset_sweep)
if(NOT none)
    message(FATAL_ERROR "spl2012's first station got a second sweep for the offset:\n${last_out}")
endif()
run(TRUE ${CLI} advise --field spl2020 --count 1 --json)
string(JSON second_x GET "${last_out}" offset_sweep placement x_mm)
string(JSON reach GET "${last_out}" offset_sweep bottom_lines_to_deg)
string(JSON needed GET "${last_out}" offset_sweep for_offset_pitch_deg)
string(JSON first_reach GET "${last_out}" offset_sweep first_bottom_lines_to_deg)
if(NOT first_reach LESS needed OR NOT reach GREATER first_reach)
    message(FATAL_ERROR "spl2020's second sweep does not carry the offset:\n${last_out}")
endif()
run(TRUE ${CLI} advise --field spl2020 --count 1)
string(FIND "${last_out}" "fit both sweeps with rank 1's offset frames" at)
if(at EQUAL -1)
    message(FATAL_ERROR "the table does not propose the second sweep:\n${last_out}")
endif()

# Given placements: facing the whole field from the own penalty mark beats facing the touch line
# from close to it, which beats facing out of the field from a corner (no line ahead).
run(TRUE ${CLI} advise --placement 2900,1900,45 --placement 0,1500,90
    --placement -1200,0,0 --json)
string(JSON mode GET "${last_out}" mode)
string(JSON n LENGTH "${last_out}" advice)
string(JSON x0 GET "${last_out}" advice 0 placement x_mm)
string(JSON h1 GET "${last_out}" advice 1 placement heading_deg)
string(JSON sees2 GET "${last_out}" advice 2 sees_lines)
string(JSON score2 GET "${last_out}" advice 2 score)
string(JSON score1 GET "${last_out}" advice 1 score)
if(NOT mode STREQUAL "given" OR NOT n EQUAL 3 OR NOT x0 EQUAL -1200 OR NOT h1 EQUAL 90
   OR sees2 OR NOT score2 EQUAL 0 OR NOT score1 GREATER 0)
    message(FATAL_ERROR "given placements ranked wrongly:\n${last_out}")
endif()

# The table names the columns and says when a placement sees no line.
run(TRUE ${CLI} advise --placement 2900,1900,45 --placement -1200,0,0)
foreach(text "bottom pitch deg" "predicted b/t/off" "mark" "a guide, not a promise" "no field line")
    string(FIND "${last_out}" "${text}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "advise table lacks '${text}':\n${last_out}")
    endif()
endforeach()

# Bad input: one line saying what is wrong.
run(FALSE ${CLI} advise --placement 100,200)
expect_error_mentioning("X_MM,Y_MM,HEADING_DEG")
run(FALSE ${CLI} advise --placement 100,abc,0)
expect_error_mentioning("100,abc,0")
run(FALSE ${CLI} advise --placement 9000,0,0)
expect_error_mentioning("off the carpet")
run(FALSE ${CLI} advise --count 0)
expect_error_mentioning("--count")
run(FALSE ${CLI} advise --field no-such-field)
expect_error_mentioning("no-such-field")

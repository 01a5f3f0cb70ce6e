# expect_command(RC NEEDLE ONE_LINE COMMAND...): runs COMMAND, checks its exit status, that stdout or
# stderr contains NEEDLE (unless empty) and, with ONE_LINE, that stderr is one line. LAST_OUT holds
# stdout afterwards.
function(expect_command expected_rc needle one_line)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL ${expected_rc})
    message(FATAL_ERROR "${ARGN}: exit ${rc}, expected ${expected_rc}\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT needle STREQUAL "")
    string(FIND "${err}${out}" "${needle}" pos)
    if(pos EQUAL -1)
      message(FATAL_ERROR "${ARGN}: output lacks '${needle}':\n${out}\n${err}")
    endif()
    if(one_line)
      # One clear line: the message ends with the only newline.
      string(REGEX MATCHALL "\n" nl "${err}")
      list(LENGTH nl n)
      if(NOT n EQUAL 1)
        message(FATAL_ERROR "${ARGN}: error is not one line:\n${err}")
      endif()
    endif()
  endif()
  set(LAST_OUT "${out}" PARENT_SCOPE)
endfunction()

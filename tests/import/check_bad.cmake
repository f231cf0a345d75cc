# check_bad.cmake: `foldspace import` on one broken scene must fail with exit status 1, print an error
# matching EXPECT (the node, the glTF JSON path, what was expected and found) and write nothing.
# -DFS=foldspace -DSCENE=... -DOUT=... -DEXPECT=regex [-DCONTENT=dir for --content]
file(REMOVE ${OUT})
set(extra "")
if(CONTENT)
  set(extra --content ${CONTENT})
endif()
execute_process(COMMAND ${FS} import ${SCENE} -o ${OUT} --no-textures ${extra} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message("${err}")
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit status 1, got ${rc}")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "the error does not match: ${EXPECT}")
endif()
if(EXISTS ${OUT})
  message(FATAL_ERROR "a refused import wrote ${OUT}")
endif()
file(GLOB left ${OUT}.tmp.*)
if(left)
  message(FATAL_ERROR "a refused import left ${left}")
endif()

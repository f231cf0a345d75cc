# check_cli.cmake: the example imports by the command, twice to byte-identical files; the result validates
# with the facts of the scene (a self-door, three rooms); an output that cannot be written is refused
# before any work. -DFS=foldspace -DSCENE=... -DDIR=output folder
file(MAKE_DIRECTORY ${DIR})
foreach(k 1 2)
  execute_process(COMMAND ${FS} import ${SCENE} -o ${DIR}/example${k}.json --no-textures --force
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "import ${k}: exit status ${rc}")
  endif()
endforeach()
file(READ ${DIR}/example1.json a HEX)
file(READ ${DIR}/example2.json b HEX)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "two imports of ${SCENE} differ")
endif()
file(RENAME ${DIR}/example1.json ${DIR}/example.json)
execute_process(COMMAND ${FS} validate ${DIR}/example.json RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "rooms 3, doors 3 \\(1 from a room to itself, 0 mirror\\), connected")
  message(FATAL_ERROR "validate: exit status ${rc}, or not the scene's facts")
endif()
execute_process(COMMAND ${FS} import ${SCENE} -o ${DIR}/no/such/folder/x.json --no-textures RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "refusing the output")
  message(FATAL_ERROR "an unwritable output: exit status ${rc}: ${err}")
endif()

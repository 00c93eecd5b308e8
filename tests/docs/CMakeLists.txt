# The manual: every relative link of README.md and docs/*.md resolves (file and #anchor), every
# "docs/X.md section N" the code cites names an existing heading, and nothing cites the notes
# kept outside the repository (check_docs.py); and the checker itself reports each kind of
# broken reference in a small tree (test_check_docs.py). Standard-library Python.
if(Python3_EXECUTABLE)
  add_test(NAME docs_links
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py
                   --root ${CILIUM_SOURCE_DIR})
  add_test(NAME docs_checker
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_docs.py)
  set_tests_properties(docs_links docs_checker PROPERTIES TIMEOUT 60 LABELS docs)
endif()
# The scene key table of docs/scenes.md is `cilium sim --keys` (the schema in sim/).
if(Python3_EXECUTABLE)
  add_test(NAME docs_scene_keys
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_keys_table.py
                   $<TARGET_FILE:cilium> ${CILIUM_SOURCE_DIR}/docs/scenes.md)
  set_tests_properties(docs_scene_keys PROPERTIES TIMEOUT 60 LABELS docs)
endif()

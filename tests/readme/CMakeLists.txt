# Every example of the README, run as written (readme_test.py); they use the
# CLI, the server and the Python package of this build.
if(TARGET ogskel_python AND TARGET ogskel-server)
  add_test(NAME readme_examples_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.py
            ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_BINARY_DIR})
  set_tests_properties(readme_examples_test PROPERTIES TIMEOUT 900)
endif()

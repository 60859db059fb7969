# The Python package (python/) with pytest (Debian's python3-pytest), on the
# build tree's package (build/python) and, for the remote tests, the server.
if(TARGET ogskel_python)
  set(env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1")
  if(TARGET ogskel-server)
    list(APPEND env "OGSKEL_SERVER_BIN=$<TARGET_FILE:ogskel-server>")
  endif()
  add_test(NAME python_tests
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${env}" TIMEOUT 600)

  # `pip install --no-build-isolation ./python` offline with Debian's
  # packages, into a temporary target, then an import and a run from there.
  add_test(NAME python_pip_install_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pip_install_test.sh ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_pip_install_test PROPERTIES TIMEOUT 1200 LABELS slow)
endif()

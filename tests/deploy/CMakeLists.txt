# Offline checks of the container image recipe, compose file and Kubernetes
# manifests (ctest -L deploy). They run node with the npm tools of
# tests/deploy/package.json (bash scripts/quickstart.sh setup installs them),
# against the ogskel and ogskel-server of this build.
#
# Only in plain builds: the image is built from a plain Release build, and a
# sanitizer build's executables load libasan/libtsan, which no image has.
if(OGSKEL_SANITIZE OR OGSKEL_TSAN OR NOT OGSKEL_BUILD_SERVICE)
  return()
endif()

find_program(OGSKEL_NODE node)
set(deploy_tests dockerfile image_contents entrypoint compose k8s_files k8s_rendered tls_overlay
                 make_secrets)
foreach(name IN LISTS deploy_tests)
  if(OGSKEL_NODE)
    add_test(NAME deploy.${name}
             COMMAND ${OGSKEL_NODE} --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/${name}.test.mjs)
  else()
    # No node: fail with the fix rather than skip.
    add_test(NAME deploy.${name} COMMAND sh -c
             "echo 'deploy tests need node and npm: bash scripts/quickstart.sh setup' >&2; exit 1")
  endif()
  set_tests_properties(deploy.${name} PROPERTIES
    LABELS deploy
    TIMEOUT 300
    ENVIRONMENT "OGSKEL_CLI=$<TARGET_FILE:ogskel>;OGSKEL_SERVER=$<TARGET_FILE:ogskel-server>;OGSKEL_BUILD_DIR=${CMAKE_BINARY_DIR}")
endforeach()
# Without kubectl the rendered check cannot run; it says so and is reported skipped
# (deploy.k8s_files still validates every file on its own).
set_tests_properties(deploy.k8s_rendered PROPERTIES SKIP_RETURN_CODE 77)

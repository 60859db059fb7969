# ogskel_warnings(target): the project's warning set, on our own targets only.
function(ogskel_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wnon-virtual-dtor
                                           -Wno-unused-parameter)
  if(OGSKEL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

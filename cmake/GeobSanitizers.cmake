# GEOB_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on everything, with
# undefined behaviour made fatal so that a test fails instead of printing.
if(GEOB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# modules: hardware blocks. Each block's pure behaviour is a SystemC-free target.
add_subdirectory(core)
add_subdirectory(grug)

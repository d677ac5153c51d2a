// Entry point of the SystemC test executables: SystemC's library owns main() and
// calls sc_main(). ctest runs each discovered test in its own process, so every
// test gets a fresh kernel (SystemC allows one elaboration per process).
#include <cstdlib>

#include <gtest/gtest.h>
#include <systemc>

int sc_main(int argc, char** argv)
{
    ::setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}

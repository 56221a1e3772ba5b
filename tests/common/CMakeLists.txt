# What several test folders share. poise_test_allocation_counter: the one way tests count heap
# allocations (allocation_counter.hpp); link it into a test executable of its own.
add_library(poise_test_allocation_counter OBJECT allocation_counter.cpp)
target_include_directories(poise_test_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_test_allocation_counter PUBLIC Eigen3::Eigen GTest::gtest
                                                    PRIVATE poise_warnings)

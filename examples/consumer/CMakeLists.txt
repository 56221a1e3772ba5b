# A program of its own that uses an installed Poise (docs/library.md):
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build /tmp/consumer && /tmp/consumer/poise_consumer
cmake_minimum_required(VERSION 3.22)
project(poise_consumer LANGUAGES CXX)

find_package(Poise 0.1 REQUIRED)

add_executable(poise_consumer main.cpp)
target_compile_features(poise_consumer PRIVATE cxx_std_20)
target_link_libraries(poise_consumer PRIVATE Poise::poise)

# A separate project that uses an installed lucent through its CMake package:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<lucent install prefix>
cmake_minimum_required(VERSION 3.16)
project(lucent_embed_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Lucent 0.1 REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE Lucent::lucent)

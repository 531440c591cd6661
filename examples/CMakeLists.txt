# A consumer of the installed aer package, built by `make test` against `cmake --install`'s
# output (not the build tree):
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
# It sets no C++ standard of its own: aer's targets carry the C++20 their headers need.
cmake_minimum_required(VERSION 3.25)
project(aer_example LANGUAGES CXX)
find_package(aer 0.2 REQUIRED)
add_executable(snapshot snapshot.cpp)
target_link_libraries(snapshot PRIVATE aer::gl)

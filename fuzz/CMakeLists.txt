# libFuzzer targets (issue 10): the .aer reader and the mesh loader. Built only with clang and
# AER_BUILD_FUZZERS=ON, which instruments every target of the build for libFuzzer, ASan and UBSan
# (top-level CMakeLists.txt); these two link libFuzzer's main. fuzz/run.sh runs them for a bounded
# time starting from tests/data/bad (`make test-fuzz`). They link aer_fuzz_core, aer_core less what
# neither reaches (top-level CMakeLists.txt).
foreach(name aer mesh)
  add_executable(aer_fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(aer_fuzz_${name} PRIVATE aer_fuzz_core)
  target_link_options(aer_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

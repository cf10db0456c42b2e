# libFuzzer targets (STABNET_FUZZ=ON, clang only; `make fuzz`, part of
# `make test`): the loaders of what users hand stabnet, built with
# -fsanitize=fuzzer,address,undefined. tests/fuzz/run_fuzzers.sh runs each
# for a bounded time on a seed corpus of the shipped files.
foreach(target scenario model dataset_csv)
  add_executable(stabnet_fuzz_${target} ${target}_fuzzer.cpp)
  target_link_libraries(stabnet_fuzz_${target} PRIVATE stabnet_config stabnet_stabilizers)
  target_link_options(stabnet_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()

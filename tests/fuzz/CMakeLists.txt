# The loaders' fuzz targets (fuzz_loaders.cpp). Every build has fuzz_corpus_<target>: the same
# code as a plain program, run by ctest over the committed corpus, tests/fuzz/corpus/<target>:
# bad inputs a user could give and every input fuzzing ever crashed on, so each finding stays a
# regression test. With GEOMATCH_FUZZ=ON (clang; scripts/build_sanitized.sh) there is also the
# libFuzzer program fuzz_<target> (target `fuzzers`), built from the same sanitized objects.
set(GEOMATCH_FUZZ_TARGETS urdf obj stl ply json jsonl zip)
if(GEOMATCH_FUZZ)
  add_custom_target(fuzzers)
endif()
foreach(t ${GEOMATCH_FUZZ_TARGETS})
  set(exes fuzz_corpus_${t})
  add_executable(fuzz_corpus_${t} fuzz_loaders.cpp)
  target_compile_definitions(fuzz_corpus_${t} PRIVATE GEOMATCH_FUZZ_DRIVER)
  add_dependencies(unit_tests fuzz_corpus_${t})
  add_test(NAME Fuzz.Corpus.${t} COMMAND fuzz_corpus_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(Fuzz.Corpus.${t} PROPERTIES LABELS unit
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  if(GEOMATCH_FUZZ)
    add_executable(fuzz_${t} fuzz_loaders.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${t})
    list(APPEND exes fuzz_${t})
  endif()
  foreach(exe ${exes})
    target_compile_definitions(${exe} PRIVATE GEOMATCH_FUZZ_TARGET="${t}")
    target_link_libraries(${exe} PRIVATE geomatch_data geomatch_eval geomatch_formats)
  endforeach()
endforeach()

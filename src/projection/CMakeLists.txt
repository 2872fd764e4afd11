target_sources(spatialrel PRIVATE projector.cpp)
# lrint() must compile to one instruction (round half to even in the default
# rounding mode) rather than a libm call that may set errno.
# Source properties are directory-scoped: the library is defined in src/.
set_source_files_properties(projector.cpp TARGET_DIRECTORY spatialrel PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno")

target_sources(spatialrel PRIVATE projector.cpp)
# lrint() must compile to one instruction (round half to even in the default
# rounding mode) rather than a libm call that may set errno.
set_source_files_properties(projector.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")

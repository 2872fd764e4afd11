target_sources(spatialrel PRIVATE trainer.cpp evaluation.cpp)

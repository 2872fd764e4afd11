target_sources(spatialrel PRIVATE trainer.cpp evaluation.cpp ranking_benchmark.cpp pose_changes.cpp)

target_sources(spatialrel PRIVATE figure.cpp embedding_plot.cpp)

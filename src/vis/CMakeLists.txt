target_sources(spatialrel PRIVATE)

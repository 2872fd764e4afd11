target_sources(spatialrel PRIVATE imitate.cpp metric_cost.cpp arrangement.cpp feasibility_cost.cpp)

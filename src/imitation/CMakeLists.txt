target_sources(spatialrel PRIVATE imitate.cpp options.cpp options_table.cpp pipeline.cpp filters.cpp report.cpp metric_cost.cpp supports.cpp contact.cpp candidates.cpp overhang.cpp local_search.cpp ranking.cpp refinement.cpp
                                  settling.cpp selection.cpp gauge.cpp feasibility_cost.cpp
                                  imitation_io.cpp)
# poses.json (imitation_io.cpp) is written and read with nlohmann-json, a
# header-only dependency of the build only: the public headers do not
# include it.
target_link_libraries(spatialrel PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

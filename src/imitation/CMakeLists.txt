target_sources(spatialrel PRIVATE imitate.cpp metric_cost.cpp contact.cpp candidates.cpp ranking.cpp refinement.cpp
                                  settling.cpp selection.cpp gauge.cpp feasibility_cost.cpp)

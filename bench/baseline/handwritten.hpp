// The hand-written kd-tree and planar hull the oracle used before PCL and
// CGAL replaced them, as a relation::Backend for bench/oracle_bench.cpp.
#pragma once

#include "relation/search.hpp"

namespace spatialrel::bench {

relation::Backend handwritten_backend();

}  // namespace spatialrel::bench

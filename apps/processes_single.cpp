// Processes without MPI: always one.
#include <cstdlib>

#include "processes.hpp"

namespace spatialrel::cli {

Processes::Processes(int*, char***) {}
Processes::~Processes() = default;
const char* Processes::backend() const { return "built without MPI"; }
void Processes::abort(int status) { std::exit(status); }

}  // namespace spatialrel::cli

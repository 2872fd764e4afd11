// The Python Model: a loaded model file, shared (immutable) between the
// Python objects and the calls that run without the GIL.
#pragma once

#include <memory>
#include <string>

#include "spatialrel/model_file.hpp"

namespace spatialrel::python {

struct Model {
  std::shared_ptr<const ModelFile> file;
  std::string path;
};

}  // namespace spatialrel::python

// col._col: the extension module behind the col Python package (python/col/).
#include <pybind11/pybind11.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"

PYBIND11_MODULE(_col, m) {
  m.doc() = "col's C++ core: environments, experts, demonstration files, policies, remote actors";
  col::py::RegisterErrors(m);
  col::py::RegisterEnvironments(m);
  col::py::RegisterDemos(m);
  col::py::RegisterPolicy(m);
  col::py::RegisterRemoteActor(m);
}

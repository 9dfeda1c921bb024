// What each binding file adds to col._col. Called once, from PYBIND11_MODULE.
#pragma once

#include <pybind11/pybind11.h>

namespace col::py {

void RegisterEnvironments(pybind11::module_& m);  // Env, VecEnv, Expert, specs
void RegisterDemos(pybind11::module_& m);         // read_demos, write_demos
void RegisterPolicy(pybind11::module_& m);        // Policy
void RegisterRemoteActor(pybind11::module_& m);   // RemoteActor

}  // namespace col::py

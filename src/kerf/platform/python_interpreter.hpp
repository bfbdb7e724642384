#pragma once
// Running the Python tools kerf uses from Debian (matplotlib for figures; the tests also
// use python3-vtk9 to read our VTK files back). The Debian modules live with
// /usr/bin/python3, which need not be the `python3` first on PATH (pyenv, venvs).
#include <string>
#include <vector>

#include "kerf/platform/child_process.hpp"  // runProcess, which runs the interpreter

namespace kerf::platform {

/// A Python 3 interpreter that imports every module in `modules`. Tried in order:
/// $KERF_PYTHON, /usr/bin/python3, `python3` on PATH. The answer is cached per module
/// list. Throws std::runtime_error naming the modules, the interpreters tried, and the
/// Debian packages that provide them.
std::string findPython(const std::vector<std::string>& modules);

}  // namespace kerf::platform

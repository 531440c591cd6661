#pragma once
// What aer throws, and when. Each public header says which of its functions throw what.
//  - aer::Error, the user's errors: anything that touches files or user input (a mesh file, a
//    .aer, a camera file, parameters a user chose, a mesh that is not a valid Mesh), with a
//    message the user can act on ("<file>: <why>"). The apps print "aer: <message>" and exit 1;
//    the Python module raises aer.Error.
//  - std::invalid_argument / std::logic_error, the programmer's errors: a call that breaks a
//    documented precondition, such as arrays that belong to another mesh or a draw before any
//    upload. Checked where the check is cheap (and then thrown, never reported as the user's
//    fault); the apps print "aer: internal error: <what>".
//  - std::bad_alloc when memory runs out; nothing else.
// Functions not documented to throw take only inputs of the types they name and do not throw
// but for std::bad_alloc.
#include <stdexcept>
#include <string>

namespace aer {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace aer

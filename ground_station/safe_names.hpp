#pragma once

#include <map>
#include <set>
#include <string>

namespace alight::ground_station {

// A name from outside (a mocap body's, a drone's id as it said it) as part of a file name or a
// topic: its bytes outside [A-Za-z0-9_.-] become '_', so it cannot leave a directory or break
// a path, and a second name that comes out the same (a space and an underscore) gets "_2",
// and so on. The same name always gets the same answer.
class SafeNames {
 public:
  std::string name_of(const std::string& name);

 private:
  std::map<std::string, std::string> names_;
  std::set<std::string> taken_;
};

}  // namespace alight::ground_station

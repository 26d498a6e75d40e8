// Loads every stored demonstration for the controller (read-only), or reports why not.
#pragma once

#include <string>
#include <vector>

#include "controller/learner.hpp"

namespace ilogmr::controller {

//! What load_demos() found.
struct LoadedDemos {
  std::vector<Demo> demos;   //!< in id order
  std::int64_t samples = 0;  //!< [-] total samples
  std::string note;          //!< non-empty when the store was missing (start empty)
};

//! Reads the store at path with DemoStore::load_all (read-only; every demonstration's checksum
//! verified). A missing file gives no demonstrations and a note. Throws store::StoreError,
//! naming the file, if it is not a valid store or any demonstration is corrupt: the controller
//! must never run on silently wrong data.
LoadedDemos load_demos(const std::string& path);

}  // namespace ilogmr::controller

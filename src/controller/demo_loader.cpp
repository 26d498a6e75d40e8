#include "controller/demo_loader.hpp"

#include <filesystem>
#include <system_error>

#include "store/demo_store.hpp"

namespace ilogmr::controller {

LoadedDemos load_demos(const std::string& path) {
  LoadedDemos out;
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (ec) throw store::StoreError(path + ": cannot check the store file: " + ec.message());
  if (!exists) {
    out.note = "no demonstration store at " + path + ": starting with no demonstrations";
    return out;
  }
  const store::DemoStore st(path, /*read_only=*/true);
  auto all = st.load_all();
  out.demos.reserve(all.size());
  for (auto& [info, samples] : all) {
    if (static_cast<std::int64_t>(samples.size()) != info.num_samples) {
      throw store::StoreError(path + ": demonstration " + std::to_string(info.id) + " holds " +
                              std::to_string(samples.size()) + " samples, its record says " +
                              std::to_string(info.num_samples));
    }
    out.samples += static_cast<std::int64_t>(samples.size());
    out.demos.push_back(Demo{info.id, std::move(samples)});
  }
  return out;
}

}  // namespace ilogmr::controller

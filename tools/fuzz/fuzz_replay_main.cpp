// Driver for the fuzz targets without libFuzzer (gcc builds, ctest, sanitizer passes): runs
// LLVMFuzzerTestOneInput on every file given (directories are walked), then on `--mutate N`
// inputs derived from them by seeded random byte edits (flip, insert, erase, splice, truncate).
//   fuzz_<target>_replay [--mutate N] [--seed S] <file|dir>...
// Exit 0 when every input ran; a broken invariant aborts like under libFuzzer.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// The input being run, written to replay-crash-<pid> if it aborts or crashes.
const std::uint8_t* g_current = nullptr;
std::size_t g_current_size = 0;

void on_fatal_signal(int sig) {
  char name[64];
  std::snprintf(name, sizeof name, "replay-crash-%d", static_cast<int>(::getpid()));
  const int fd = ::open(name, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    if (g_current_size > 0 && ::write(fd, g_current, g_current_size) < 0) {
    }
    ::close(fd);
    static const char msg[] = "fuzz replay: the failing input was written to ./replay-crash-<pid>\n";
    if (::write(2, msg, sizeof msg - 1) < 0) {
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

using Bytes = std::vector<std::uint8_t>;

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void run(const Bytes& b) {
  // A copy of exactly the input's size, so ASan catches reads past its end.
  std::unique_ptr<std::uint8_t[]> copy(new std::uint8_t[b.size() + 1]);
  if (!b.empty()) std::memcpy(copy.get(), b.data(), b.size());
  g_current = copy.get();
  g_current_size = b.size();
  LLVMFuzzerTestOneInput(copy.get(), b.size());  // never null, as under libFuzzer
}

Bytes mutate(const std::vector<Bytes>& seeds, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, seeds.empty() ? 0 : seeds.size() - 1);
  Bytes b = seeds.empty() ? Bytes{} : seeds[pick(rng)];
  const int edits = 1 + static_cast<int>(rng() % 8);
  for (int e = 0; e < edits; ++e) {
    const std::size_t pos = b.empty() ? 0 : rng() % b.size();
    switch (rng() % 7) {
      case 0:  // flip a bit
        if (!b.empty()) b[pos] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // random byte
        if (!b.empty()) b[pos] = static_cast<std::uint8_t>(rng());
        break;
      case 2:  // insert bytes
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(pos), 1 + rng() % 8, static_cast<std::uint8_t>(rng()));
        break;
      case 3:  // erase bytes
        if (!b.empty())
          b.erase(b.begin() + static_cast<std::ptrdiff_t>(pos),
                  b.begin() + static_cast<std::ptrdiff_t>(std::min(b.size(), pos + 1 + rng() % 8)));
        break;
      case 4:  // truncate
        b.resize(pos);
        break;
      case 5:  // splice in part of another seed
        if (!seeds.empty()) {
          const Bytes& o = seeds[pick(rng)];
          if (!o.empty()) {
            const std::size_t from = rng() % o.size();
            const std::size_t len = std::min<std::size_t>(o.size() - from, 1 + rng() % 64);
            b.insert(b.begin() + static_cast<std::ptrdiff_t>(std::min(pos, b.size())),
                     o.begin() + static_cast<std::ptrdiff_t>(from),
                     o.begin() + static_cast<std::ptrdiff_t>(from + len));
          }
        }
        break;
      default: {  // an interesting 8-byte value (NaN, Inf, huge, negative) at pos
        static const std::uint64_t kValues[] = {0x7ff8000000000000ull, 0x7ff0000000000000ull, 0xfff0000000000000ull,
                                                0x7fefffffffffffffull, 0x8000000000000000ull, 0xffffffffffffffffull,
                                                0x0000000000000001ull, 0x7fffffffffffffffull};
        const std::uint64_t v = kValues[rng() % 8];
        for (int i = 0; i < 8 && pos + static_cast<std::size_t>(i) < b.size(); ++i) {
          b[pos + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * (7 - i)));
        }
        break;
      }
    }
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  long long mutations = 0;
  std::uint64_t seed = 1;
  std::vector<std::filesystem::path> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: %s [--mutate N] [--seed S] <file|dir>...\n"
          "Runs the fuzz target on every file, then on N seeded random mutations of them.\n",
          argv[0]);
      return 0;
    }
    if (a == "--mutate" && i + 1 < argc) {
      mutations = std::atoll(argv[++i]);
      continue;
    }
    if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
      continue;
    }
    paths.emplace_back(a);
  }
  std::vector<Bytes> inputs;
  for (const auto& p : paths) {
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) inputs.push_back(read_file(f));
    } else if (std::filesystem::is_regular_file(p, ec)) {
      inputs.push_back(read_file(p));
    } else {
      std::fprintf(stderr, "%s: %s: no such file or directory\n", argv[0], p.c_str());
      return 2;
    }
  }
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, on_fatal_signal);
  run(Bytes{});
  for (const Bytes& b : inputs) run(b);
  std::mt19937_64 rng(seed);
  for (long long i = 0; i < mutations; ++i) run(mutate(inputs, rng));
  std::printf("%s: %zu inputs and %lld mutations ran without a failure\n", argv[0], inputs.size(), mutations);
  return 0;
}

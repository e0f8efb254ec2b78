// Fuzz target: case.toml (toml++ and immerse's checks), then validate() and
// the effective configuration written back as TOML: what load_config and
// validate accept, to_toml must write as TOML that reads back the same
// (it is stored in every output).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/config.hpp"
#include "core/error.hpp"
#include "fuzz_input.hpp"

namespace {

// validate() probes every output path; keep only those inside the scratch
// folder so the fuzzer never touches files elsewhere.
void keep_scratch_outputs(immerse::Config& c) {
  const std::string dir = fuzz::scratch_dir().string() + "/";
  std::erase_if(c.outputs, [&](const std::string& p) { return p.compare(0, dir.size(), dir) != 0; });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_input(data, size, "case.toml");
  try {
    immerse::Config c = immerse::load_config(path);
    keep_scratch_outputs(c);
    immerse::validate(c, path);
    const std::string toml = c.to_toml();
    const std::string again_path = fuzz::write_input(
        reinterpret_cast<const std::uint8_t*>(toml.data()), toml.size(), "effective.toml");
    immerse::Config again;
    try {
      again = immerse::load_config(again_path);
    } catch (const immerse::InputError& e) {
      std::fprintf(stderr, "fuzz: to_toml wrote what load_config rejects: %s\n--\n%s--\n", e.what(),
                   toml.c_str());
      std::abort();
    }
    if (again.to_toml() != toml) fuzz::broken("to_toml does not read back the same");
  } catch (const immerse::InputError&) {
  } catch (const immerse::OutputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: unexpected exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}

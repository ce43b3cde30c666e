// Helpers shared by the test binaries: temporary folders, file reading, running tools.
#include "tests/support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "framebuffers/half.h"
#include "framebuffers/plan.h"

namespace fbtrace::test {

std::filesystem::path source_dir() {
    return FBTRACE_SOURCE_DIR;
}
std::filesystem::path binary_dir() {
    return FBTRACE_BINARY_DIR;
}

TempDir::TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fbtrace-test-").string();
    pattern.append(6, 'X');  // mkdtemp's template
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
    path_ = buf.data();
}

TempDir::~TempDir() {
    std::error_code ec;
    // Restore write permission first: some tests make folders read-only.
    for (auto it = std::filesystem::recursive_directory_iterator(path_, ec);
         it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
        std::filesystem::permissions(it->path(), std::filesystem::perms::owner_all,
                                     std::filesystem::perm_options::add, ec);
    }
    std::filesystem::remove_all(path_, ec);
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void write_text(const std::filesystem::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) {
        if (c == '\'')
            q += "'\\''";
        else
            q += c;
    }
    return q + "'";
}

bool require_all() {
    const char* v = std::getenv("FBTRACE_REQUIRE_ALL");
    return v && std::string_view(v) == "1";
}

RunResult run(const std::string& command) {
    TempDir dir;
    const std::string out = (dir.path() / "out").string();
    const std::string err = (dir.path() / "err").string();
    const std::string full = command + " >" + shell_quote(out) + " 2>" + shell_quote(err);
    const int status = std::system(full.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
}

namespace {

// xorshift32: a fixed sequence per seed.
std::uint32_t next(std::uint32_t& state) {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return state;
}

constexpr std::array<float, 10> kFloats = {0.0f,    1.0f,  0.5f,     -3.25f,    1e30f,
                                           -1e-40f, 65504, 1.0f / 3, 123456.7f, 2.0e-38f};

}  // namespace

fb::TypedImage sample_image(fb::DataTypeId type, int width, int height, std::uint32_t seed) {
    fb::TypedImage im;
    // Cryptomatte types: the default ranks; deep: the deep buffer's layout, filled below.
    im.allocate(type, width, height,
                type == fb::DataTypeId::kDeep ? fb::kDeepComponents : 2 * fb::kDefaultRanks);
    std::uint32_t state = seed * 2654435761u + 12345u;
    const int n = im.components();
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            if (type == fb::DataTypeId::kDeep) {  // 0 to 3 surfaces front to back
                const int surfaces = static_cast<int>(next(state) % 4);
                im.set_float(x, y, 0, static_cast<float>(surfaces));
                float z = 1.0f;
                for (int k = 0; k < surfaces; ++k) {
                    const int r = 1 + k * fb::kDeepRecord;
                    for (int c = 0; c < 4; ++c)
                        im.set_float(x, y, r + c, static_cast<float>(next(state) % 1000) / 1000);
                    z += static_cast<float>(next(state) % 100) / 10;
                    im.set_float(x, y, r + 4, z);
                    z += static_cast<float>(next(state) % 10) / 10;
                    im.set_float(x, y, r + 5, z);
                    im.set_float(x, y, r + 6, static_cast<float>(next(state) % 1000));
                    im.set_uint(x, y, r + 7, next(state));
                }
                continue;
            }
            if (type == fb::DataTypeId::kRgbe) {
                const std::uint32_t r = next(state);
                if (r % 7 == 0) continue;  // some black pixels (E = 0)
                for (int c = 0; c < 3; ++c)
                    im.set_uint(x, y, c, next(state) & 0xffu);
                im.set_uint(x, y, static_cast<int>(r % 3), 0x80u | (next(state) & 0x7fu));
                // Exponents from 32 up: smaller ones decode below 1e-32, which encodes as black.
                im.set_uint(x, y, 3, 32u + next(state) % 224u);
                continue;
            }
            for (int c = 0; c < n; ++c) {
                const std::uint32_t r = next(state);
                switch (im.component()) {
                    case fb::ComponentType::kU8:
                    case fb::ComponentType::kU16:
                    case fb::ComponentType::kU32:
                        im.set_uint(x, y, c, r);
                        break;
                    case fb::ComponentType::kBit:
                        im.set_uint(x, y, c, r & 1u);
                        break;
                    case fb::ComponentType::kFloat:
                        im.set_float(x, y, c,
                                     r % 2 ? kFloats[r / 2 % kFloats.size()]
                                           : std::bit_cast<float>(r & 0xbf7fffffu));
                        break;
                    case fb::ComponentType::kHalf:
                        // Any bits but exponent 31 (Inf, NaN): finite, subnormals included.
                        im.set_uint(x, y, c, (r & 0xffffu) % 0x7c00u | (r & 0x8000u));
                        break;
                }
            }
        }
    return im;
}

}  // namespace fbtrace::test

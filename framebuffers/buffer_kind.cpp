// The buffer-kind table's text that depends on a data type as well as on the buffer.
#include "framebuffers/buffer_kind.h"

namespace fbtrace::fb {
namespace {

struct RgbaAs {
    Semantic semantic;
    std::string_view convention;
};
constexpr std::array<RgbaAs, 2> kRgbaAs = {{
    {Semantic::kAlpha, "alpha 0..1; no hit: 0"},
    {Semantic::kRgbe,
     "Radiance RGBE bytes as R G B A (v/255): mantissas R G B, exponent A; no alpha"},
}};

}  // namespace

std::string_view rgba_convention(Semantic semantic) {
    for (const RgbaAs& r : kRgbaAs)
        if (r.semantic == semantic) return r.convention;
    return buffer_kind(BufferId::kRgba).exr_convention;
}

}  // namespace fbtrace::fb

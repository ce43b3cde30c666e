// The .mi options block (SCENE.md "options"; semantics and defaults from SPEC.md §4).
#include <cctype>

#include "renderer/mi/parser_impl.h"

namespace fbtrace::mi::detail {
namespace {

// `+`/`-` of a user buffer declared without a sign: interpolate colours and alpha (s types
// are alpha), keep the last sample of everything else (the seed's defaults per type).
fb::Interp unsigned_mode(fb::DataTypeId type) {
    switch (fb::data_type(type).semantic) {
        case fb::Semantic::kColorAlpha:
        case fb::Semantic::kColor:
        case fb::Semantic::kRgbe:
        case fb::Semantic::kAlpha:
            return fb::Interp::kInterpolate;
        default:
            return fb::Interp::kLast;
    }
}

// "fbN content" -> N, or -1 when `name` is not of that form.
int content_option_buffer(const std::string& name) {
    constexpr std::string_view kSuffix = " content";
    if (name.size() <= 2 + kSuffix.size() || name.compare(0, 2, "fb") != 0 ||
        name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0)
        return -1;
    const std::string digits = name.substr(2, name.size() - 2 - kSuffix.size());
    if (digits.size() > 3) return 1000;
    for (char c : digits)
        if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
    return std::stoi(digits);
}

std::string content_names() {
    std::string out;
    for (int c = 0; c <= static_cast<int>(fb::UserContent::kSamples); ++c)
        out +=
            (out.empty() ? "" : ", ") + std::string(fb::name_of(static_cast<fb::UserContent>(c)));
    return out;
}

}  // namespace

void Parser::parse_options(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.options, render::SceneDesc::Kind::kOptions, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    // `object space`, `light …`, `material …` and `shader …` are options keywords too.
    while (!block_done("options", b->name, b->loc, {"object", "light", "material", "shader"})) {
        render::Options& o = scene_.options[i];
        if (at(TokenKind::kString)) {
            if (!string_option(o)) skip_line();
        } else if (std::optional<Token> k = keyword("options")) {
            if (!options_keyword(o, *k)) skip_line();
        }
    }
}

bool Parser::options_keyword(render::Options& o, const Token& kw) {
    const std::string& k = kw.text;
    const SourceLoc where = loc(kw);
    if (k == "samples") {
        std::optional<int> a = integer(k);
        if (!a) return false;
        if (at(TokenKind::kNumber)) {
            std::optional<int> b = integer(k);
            if (!b) return false;
            if (*a > *b) {
                diags_.error(where, "samples: the minimum " + std::to_string(*a) +
                                        " is greater than the maximum " + std::to_string(*b));
                return true;
            }
            o.samples_min = *a;
            o.samples_max = *b;
        } else {
            o.samples_min = *a - 2;
            o.samples_max = *a;
        }
        return true;
    }
    if (k == "contrast") {
        std::vector<double> v;
        while (at(TokenKind::kNumber) && v.size() < 4)
            v.push_back(take().number);
        if (v.size() == 1) v.assign(4, v[0]);
        if (v.size() == 3) v.push_back((v[0] + v[1] + v[2]) / 3.0);
        if (v.size() != 4) {
            expected("3 or 4 numbers (r g b [a])", k);
            return false;
        }
        for (std::size_t c = 0; c < 4; ++c) {
            if (v[c] < 0) {
                diags_.error(where, "contrast must not be negative");
                return true;
            }
            o.contrast[c] = static_cast<float>(v[c]);
        }
        return true;
    }
    if (k == "filter") {
        accept_ident("clip");  // mental ray 3.x "clip mitchell" / "clip lanczos"
        const SourceLoc kind_at = here();
        std::optional<std::string> kind = word(k);
        if (!kind) return false;
        std::optional<fb::FilterKind> f = fb::find_filter(*kind);
        if (!f) {
            diags_.error(kind_at, "unknown filter \"" + *kind +
                                      "\" (one of: box, triangle, gauss, mitchell, lanczos)");
            return false;
        }
        o.filter.kind = *f;
        o.filter.width = o.filter.height = fb::default_filter_width(*f);
        if (at(TokenKind::kNumber)) {
            o.filter.width = o.filter.height = static_cast<float>(take().number);
            if (at(TokenKind::kNumber)) o.filter.height = static_cast<float>(take().number);
            if (!(o.filter.width > 0 && o.filter.height > 0))
                diags_.error(where, "filter width and height must be positive");
        }
        return true;
    }
    if (k == "jitter") {
        std::optional<double> j = number(k);
        if (!j) return false;
        if (*j < 0) diags_.error(where, "jitter must be 0 or more, found " + format_number(*j));
        o.jitter = static_cast<float>(*j);
        return true;
    }
    if (k == "samplelock") {
        o.samplelock = flag();
        return true;
    }
    if (k == "shutter") {
        std::optional<double> a = number(k);
        if (!a) return false;
        if (at(TokenKind::kNumber)) {
            o.shutter_delay = static_cast<float>(*a);
            o.shutter_close = static_cast<float>(take().number);
        } else {
            o.shutter_delay = 0.0f;
            o.shutter_close = static_cast<float>(*a);
        }
        return true;
    }
    if (k == "motion") {
        if (accept_ident("steps")) {
            std::optional<int> n = integer("motion steps");
            if (!n) return false;
            if (*n < 1) diags_.error(where, "motion steps must be 1 or more");
            o.motion_steps = *n;
        } else {
            o.motion = flag();
        }
        return true;
    }
    if (k == "frame") {
        if (at_ident("buffer")) return frame_buffer(o, kw);
        skip_unsupported("options", kw);
        return true;
    }
    if (k == "dither") {
        o.convert.dither = flag();
        return true;
    }
    if (k == "premultiply") {
        o.convert.premultiply = flag();
        return true;
    }
    if (k == "desaturate") {
        o.convert.desaturate = flag();
        return true;
    }
    if (k == "colorclip") {
        std::optional<std::string> mode = word(k);
        if (!mode) return false;
        if (*mode == "rgb") {
            o.convert.colorclip = fb::ColorClip::kRgb;
        } else if (*mode == "alpha") {
            o.convert.colorclip = fb::ColorClip::kAlpha;
        } else if (*mode == "raw") {
            o.convert.colorclip = fb::ColorClip::kRaw;
        } else {
            diags_.error(where, "colorclip must be rgb, alpha or raw, found \"" + *mode + "\"");
        }
        return true;
    }
    if (k == "gamma") {
        std::optional<double> g = number(k);
        if (!g) return false;
        if (!(*g > 0)) diags_.error(where, "gamma must be positive");
        o.convert.gamma = static_cast<float>(*g);
        return true;
    }
    if (k == "output") {
        o.output_shaders = flag();
        return true;
    }
    if (k == "trace" && accept_ident("depth")) {
        std::optional<int> r = integer("trace depth");
        if (!r) return false;
        // Missing values: refraction as reflection, the sum as their sum (ours).
        int refract = *r;
        if (at(TokenKind::kNumber)) {
            std::optional<int> v = integer("trace depth");
            if (!v) return false;
            refract = *v;
        }
        int sum = *r + refract;
        if (at(TokenKind::kNumber)) {
            std::optional<int> v = integer("trace depth");
            if (!v) return false;
            sum = *v;
        }
        if (*r < 0 || refract < 0 || sum < 0)
            diags_.error(where, "trace depth must not be negative");
        o.trace_depth = {*r, refract, sum};
        return true;
    }
    if (k == "shadow") {
        // on, off, or a shadow mode (sort, segments) that implies on.
        if (at(TokenKind::kIdent) && same_line(peek())) {
            o.shadow = take().text != "off";
        } else {
            o.shadow = flag();
        }
        return true;
    }
    if (k == "face") {
        std::optional<std::string> f = word(k);
        if (!f) return false;
        if (*f == "front") {
            o.face = render::Face::kFront;
        } else if (*f == "back") {
            o.face = render::Face::kBack;
        } else if (*f == "both") {
            o.face = render::Face::kBoth;
        } else {
            diags_.error(where, "face must be front, back or both, found \"" + *f + "\"");
        }
        return true;
    }
    skip_unsupported("options", kw);
    return true;
}

bool Parser::frame_buffer(render::Options& o, const Token& kw) {
    take();  // buffer
    const SourceLoc where = loc(kw);
    const SourceLoc n_at = here();
    std::optional<int> n = integer("frame buffer");
    if (!n) return false;
    if (*n < 0 || *n >= fb::kUserBufferCount) {
        diags_.error(n_at, "user frame buffer " + std::to_string(*n) + " does not exist (0 to 7)");
        return false;
    }
    const SourceLoc type_at = here();
    std::optional<std::string> text = string("frame buffer " + std::to_string(*n));
    if (!text) return false;
    std::string_view type = *text;
    std::optional<fb::Interp> mode;
    if (!type.empty() && (type[0] == '+' || type[0] == '-')) {
        mode = type[0] == '+' ? fb::Interp::kInterpolate : fb::Interp::kLast;
        type.remove_prefix(1);
    }
    std::optional<fb::DataTypeId> id = fb::find_data_type(type);
    if (!id) {
        diags_.error(type_at, "unknown data type \"" + std::string(type) + "\" for frame buffer " +
                                  std::to_string(*n));
        return true;
    }
    fb::UserBufferDecl& d = o.user_buffers[static_cast<std::size_t>(*n)];
    d.declared = true;
    d.type = *id;
    d.mode = mode ? *mode : unsigned_mode(*id);
    o.user_buffer_locs[static_cast<std::size_t>(*n)] = where;
    return true;
}

bool Parser::string_option(render::Options& o) {
    const Token option = take();
    const int n = content_option_buffer(option.text);
    if (n < 0) {
        diags_.warn_once(
            "mi:string-option", loc(option),
            "string options other than \"fbN content\" are ignored (here \"" + option.text + "\")");
        skip_line();
        return true;
    }
    if (n >= fb::kUserBufferCount) {
        diags_.error(loc(option), "\"" + option.text + "\": user buffers are fb0 to fb7");
        return false;
    }
    const SourceLoc value_at = here();
    std::optional<std::string> content = string(option.text);
    if (!content) return false;
    std::optional<fb::UserContent> c = fb::find_user_content(*content);
    if (!c) {
        diags_.error(value_at, "unknown content \"" + *content + "\" for \"" + option.text +
                                   "\" (one of: " + content_names() + ")");
        return true;
    }
    o.user_buffers[static_cast<std::size_t>(n)].content = *c;
    return true;
}

}  // namespace fbtrace::mi::detail

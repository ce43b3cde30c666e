// The `null` format (seed table: "null, deleted on close, write only"): accepts every type and
// writes nothing lasting, so a render can compute a buffer without storing it.
#include "output/formats/null_format.h"

#include <climits>

namespace fbtrace::output {
namespace {

bool write_null(const fb::TypedImage&, const WriteOptions&, ByteSink& sink) {
    // Removes the temporary file now; the caller's commit() then has nothing to rename.
    sink.abandon();
    return sink.ok();
}

}  // namespace

const FormatDesc& null_format() {
    static const FormatDesc kRow = {
        .keyword = "null",
        .extensions = {},
        .types = every_type(),
        .compression = "--",
        .line_order = LineOrder::kNone,
        .description = "null, deleted on close, write only",
        .max_dimension = INT_MAX,
        .encode = write_null,
        .read = nullptr,
        .sniff = nullptr,
        .lasting = false,
    };
    return kRow;
}

}  // namespace fbtrace::output

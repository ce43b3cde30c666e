// The `null` format (seed table: "null, deleted on close, write only"): accepts every type and
// writes nothing lasting, so a render can compute a buffer without storing it.
#include "output/formats/null_format.h"

namespace fbtrace::output {

bool write_null(const fb::TypedImage&, const WriteOptions&, ByteSink& sink) {
    // Removes the temporary file now; the caller's commit() then has nothing to rename.
    sink.abandon();
    return sink.ok();
}

}  // namespace fbtrace::output

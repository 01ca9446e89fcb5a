// Recognizers for the benchmarks, holding their views as iomd does. With
// SetCompactViews(true, cache_bytes) (iom-recog-bench --compact-views),
// every recognizer made here keeps compact views (view_cache.h) and loads
// the full keys of the views it verifies from the encoded blobs AddView
// stored (an in-memory stand-in for the store: the blobs are decoded at
// each load, as iomd's loader decodes the store's). Without it, the plain
// recognizer with every key in memory.
//
// Thread-safety: SetCompactViews before any other call; the rest may be
// called from one thread per recognizer.
#ifndef IOM_BENCH_RECOG_GALLERY_H_
#define IOM_BENCH_RECOG_GALLERY_H_

#include <cstddef>
#include <cstdint>
#include <memory>

#include "server/recog/recognizer.h"

namespace iom::recog::bench {

void SetCompactViews(bool compact, size_t cache_bytes);
bool CompactViews();

std::unique_ptr<Recognizer> MakeRecognizer(const RecognizerConfig& config);
// AddView, and in compact mode the view's blob into the stand-in store.
Status AddStoredView(Recognizer& rec, int64_t instance_id, int64_t view_id,
                     const KeyView& key);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_GALLERY_H_

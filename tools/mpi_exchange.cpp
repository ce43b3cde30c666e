// MpiExchange: rank 0 deals a frame's tiles out in batches that shrink as the frame fills
// (render::batch_size) and renders batches itself; every other rank asks for a batch, renders
// it, sends its pixels back and asks for the next. See docs/distributed.md.
#include "tools/mpi_exchange.h"

#include <mpi.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <list>
#include <mutex>
#include <thread>

namespace fbtrace::tools {
namespace {

using render::TileBatch;

constexpr int kWork = 1;    // to rank 0: [begin, end) of the batch done, the rank's threads
constexpr int kTiles = 2;   // from rank 0: [begin, end) of the next batch; empty: none left
constexpr int kPixels = 3;  // to rank 0: the pixels of the batch done (TileWork::pack)
constexpr std::chrono::microseconds kShortestPause{20};
constexpr std::chrono::microseconds kLongestPause{2000};
constexpr std::chrono::microseconds kPendingPause{200};

// The next batch of a frame's tiles (render::batch_size), for any rank, on any thread of
// rank 0.
class Dealer {
  public:
    Dealer(std::size_t tiles, int ranks) : tiles_(tiles), ranks_(ranks) {}

    TileBatch next(std::size_t threads) {
        const std::lock_guard<std::mutex> lock(mutex_);
        const std::size_t size = render::batch_size(tiles_ - next_, threads, ranks_);
        const TileBatch b{next_, next_ + size};
        next_ += size;
        return b;
    }

  private:
    std::mutex mutex_;
    const std::size_t tiles_;
    const int ranks_;
    std::size_t next_ = 0;
};

std::size_t concurrency() {
    return static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()));
}

}  // namespace

std::unique_ptr<MpiExchange> MpiExchange::start(int* argc, char*** argv, std::string& error) {
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
        error = "MPI_Init_thread failed";
        return nullptr;
    }
    if (provided < MPI_THREAD_SERIALIZED) {
        MPI_Finalize();
        error = "this MPI gives no MPI_THREAD_SERIALIZED (rank 0 schedules on a thread)";
        return nullptr;
    }
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    return std::unique_ptr<MpiExchange>(new MpiExchange(rank, ranks));
}

MpiExchange::~MpiExchange() {
    MPI_Finalize();
}

int MpiExchange::agree(int exit_code, const std::string& failure,
                       std::vector<std::string>& failures) {
    int worst = 0;
    MPI_Allreduce(&exit_code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (worst == 0) return 0;
    // Rank 0 learns who failed and why.
    const int mine[2] = {exit_code, static_cast<int>(std::min<std::size_t>(failure.size(), 4096))};
    std::vector<int> all(2 * static_cast<std::size_t>(ranks_));
    MPI_Gather(mine, 2, MPI_INT, all.data(), 2, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<int> lengths(static_cast<std::size_t>(ranks_)), offsets(lengths.size());
    int total = 0;
    for (int r = 0; r < ranks_; ++r) {
        lengths[r] = all[2 * r + 1];
        offsets[r] = total;
        total += lengths[r];
    }
    std::string text(static_cast<std::size_t>(std::max(total, 1)), '\0');
    MPI_Gatherv(failure.data(), mine[1], MPI_CHAR, text.data(), lengths.data(), offsets.data(),
                MPI_CHAR, 0, MPI_COMM_WORLD);
    if (rank_ != 0) return worst;
    for (int r = 1; r < ranks_; ++r) {
        if (all[2 * r] == 0) continue;
        std::string why = text.substr(static_cast<std::size_t>(offsets[r]),
                                      static_cast<std::size_t>(lengths[r]));
        if (why.empty()) why = "failed with exit code " + std::to_string(all[2 * r]);
        failures.push_back("rank " + std::to_string(r) + ": " + why);
    }
    return worst;
}

void MpiExchange::abort(int exit_code) {
    MPI_Abort(MPI_COMM_WORLD, exit_code);
    std::_Exit(exit_code);  // MPI_Abort does not return; this says so to the compiler
}

bool MpiExchange::distribute(render::TileWork& work) {
    if (rank_ == 0) return schedule(work);
    serve(work);
    return true;
}

// Rank 0: a thread answers the other ranks while this one renders its own batches. A rank's
// header names the batch it has just rendered and asks for the next; the reply goes at once,
// and the batch's pixels, sent apart, are received without waiting (MPI_Irecv) and copied in
// when they have come, while the ranks render on.
bool MpiExchange::schedule(render::TileWork& work) {
    Dealer dealer(work.tiles(), ranks_);
    bool whole = true;
    std::thread answering([&] {
        struct Incoming {
            TileBatch batch;
            std::vector<std::uint8_t> bytes;
            MPI_Request request = MPI_REQUEST_NULL;
        };
        std::list<Incoming> incoming;
        int finished = 0;
        // Polling, not a blocking receive: MPI would spin the core this rank renders on. The
        // pause doubles while nothing happens, to 2 ms (0.2 ms while pixels are on their way:
        // without single-copy shared memory or RDMA, a transfer moves only when both sides
        // call MPI), and is short again after a message, so an idle frame costs few wake-ups
        // and the small batches at its end get quick answers.
        auto pause = kShortestPause;
        while (finished < ranks_ - 1 || !incoming.empty()) {
            bool busy = false;
            for (auto it = incoming.begin(); it != incoming.end();) {
                int in = 0;
                MPI_Status got;
                MPI_Test(&it->request, &in, &got);
                if (!in) {
                    ++it;
                    continue;
                }
                // A longer message fails the receive (MPI_ERR_TRUNCATE, fatal); a shorter
                // one is caught here.
                int size = 0;
                MPI_Get_count(&got, MPI_BYTE, &size);
                if (static_cast<std::size_t>(size) != it->bytes.size() ||
                    !work.unpack(it->batch, it->bytes.data(), it->bytes.size()))
                    whole = false;
                it = incoming.erase(it);
                busy = true;
            }
            int arrived = 0;
            MPI_Status status;
            MPI_Iprobe(MPI_ANY_SOURCE, kWork, MPI_COMM_WORLD, &arrived, &status);
            if (arrived) {
                std::uint64_t head[3] = {0, 0, 1};
                MPI_Recv(head, 3, MPI_UINT64_T, status.MPI_SOURCE, kWork, MPI_COMM_WORLD,
                         MPI_STATUS_IGNORE);
                const TileBatch next = dealer.next(head[2]);
                const std::uint64_t reply[2] = {next.begin, next.end};
                MPI_Send(reply, 2, MPI_UINT64_T, status.MPI_SOURCE, kTiles, MPI_COMM_WORLD);
                if (next.empty()) ++finished;
                const TileBatch done{head[0], head[1]};
                if (done.end > work.tiles()) {
                    whole = false;
                } else if (!done.empty()) {
                    Incoming& in = incoming.emplace_back();
                    in.batch = done;
                    in.bytes.resize(work.packed_size(done));
                    MPI_Irecv(in.bytes.data(), static_cast<int>(in.bytes.size()), MPI_BYTE,
                              status.MPI_SOURCE, kPixels, MPI_COMM_WORLD, &in.request);
                }
                busy = true;
            }
            if (busy) {
                pause = kShortestPause;
                continue;
            }
            std::this_thread::sleep_for(pause);
            pause = std::min(2 * pause, incoming.empty() ? kLongestPause : kPendingPause);
        }
    });
    for (TileBatch b = dealer.next(concurrency()); !b.empty(); b = dealer.next(concurrency()))
        work.render(b);
    answering.join();
    return whole;
}

// Any other rank: renders the batches it is given. The pixels of each go with MPI_Isend, and
// the rank asks for the next batch at once; their buffer is reused only when that send is
// complete, after the next batch has rendered.
void MpiExchange::serve(render::TileWork& work) {
    TileBatch done;
    std::vector<std::uint8_t> pixels;
    MPI_Request sending = MPI_REQUEST_NULL;
    for (;;) {
        const std::uint64_t head[3] = {done.begin, done.end, concurrency()};
        MPI_Send(head, 3, MPI_UINT64_T, 0, kWork, MPI_COMM_WORLD);
        std::uint64_t reply[2] = {0, 0};
        MPI_Recv(reply, 2, MPI_UINT64_T, 0, kTiles, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        const TileBatch next{reply[0], reply[1]};
        if (next.empty()) break;
        work.render(next);
        MPI_Wait(&sending, MPI_STATUS_IGNORE);
        pixels.clear();
        work.pack(next, pixels);
        if (pixels.size() > static_cast<std::size_t>(INT_MAX)) {
            // A batch is a few tiles; this is a frame far beyond any limit.
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
        MPI_Isend(pixels.data(), static_cast<int>(pixels.size()), MPI_BYTE, 0, kPixels,
                  MPI_COMM_WORLD, &sending);
        done = next;
    }
    MPI_Wait(&sending, MPI_STATUS_IGNORE);
}

}  // namespace fbtrace::tools

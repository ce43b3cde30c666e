// MpiExchange: rank 0 deals a frame's tiles out in batches that shrink as the frame fills
// (render::batch_size) and renders batches itself; every other rank asks for a batch, renders
// it, and sends its pixels back with the next request. See docs/distributed.md.
#include "tools/mpi_exchange.h"

#include <mpi.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

namespace fbtrace::tools {
namespace {

using render::TileBatch;

constexpr int kWork = 1;   // to rank 0: [begin, end, threads] of the batch done, its pixels
constexpr int kTiles = 2;  // from rank 0: [begin, end) of the next batch; empty: none left
constexpr std::size_t kHeader = 3 * sizeof(std::uint64_t);
constexpr std::chrono::microseconds kShortestPause{20};
constexpr std::chrono::microseconds kLongestPause{2000};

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

// Rank 0: a thread answers the other ranks while this one renders its own batches.
bool MpiExchange::schedule(render::TileWork& work) {
    Dealer dealer(work.tiles(), ranks_);
    bool whole = true;
    std::thread answering([&] {
        std::vector<std::uint8_t> message;
        int finished = 0;
        // Polling, not a blocking receive: MPI would spin the core this rank renders on. The
        // pause doubles while nothing comes (to 2 ms) and is short again after a message, so
        // an idle frame costs few wake-ups and the small batches at its end get quick answers.
        auto pause = kShortestPause;
        while (finished < ranks_ - 1) {
            int arrived = 0;
            MPI_Status status;
            MPI_Iprobe(MPI_ANY_SOURCE, kWork, MPI_COMM_WORLD, &arrived, &status);
            if (!arrived) {
                std::this_thread::sleep_for(pause);
                pause = std::min(2 * pause, kLongestPause);
                continue;
            }
            pause = kShortestPause;
            int size = 0;
            MPI_Get_count(&status, MPI_BYTE, &size);
            message.resize(static_cast<std::size_t>(size));
            MPI_Recv(message.data(), size, MPI_BYTE, status.MPI_SOURCE, kWork, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            std::uint64_t head[3] = {0, 0, 1};
            if (message.size() >= kHeader) std::memcpy(head, message.data(), kHeader);
            // The next batch first: the rank renders while this one's pixels are copied in.
            const TileBatch next = dealer.next(head[2]);
            const std::uint64_t reply[2] = {next.begin, next.end};
            MPI_Send(reply, 2, MPI_UINT64_T, status.MPI_SOURCE, kTiles, MPI_COMM_WORLD);
            if (next.empty()) ++finished;
            const TileBatch done{head[0], head[1]};
            if (message.size() < kHeader ||
                (!done.empty() &&
                 !work.unpack(done, message.data() + kHeader, message.size() - kHeader)))
                whole = false;
        }
    });
    for (TileBatch b = dealer.next(concurrency()); !b.empty(); b = dealer.next(concurrency()))
        work.render(b);
    answering.join();
    return whole;
}

// Any other rank: asks for a batch with the pixels of the one before, until none is left.
void MpiExchange::serve(render::TileWork& work) {
    TileBatch done;
    for (;;) {
        std::vector<std::uint8_t> message(kHeader);
        const std::uint64_t head[3] = {done.begin, done.end, concurrency()};
        std::memcpy(message.data(), head, kHeader);
        if (!done.empty()) work.pack(done, message);
        if (message.size() > static_cast<std::size_t>(INT_MAX)) {
            // A batch is a few tiles; this is a frame far beyond any limit.
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
        MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kWork,
                 MPI_COMM_WORLD);
        std::uint64_t reply[2] = {0, 0};
        MPI_Recv(reply, 2, MPI_UINT64_T, 0, kTiles, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        const TileBatch next{reply[0], reply[1]};
        if (next.empty()) return;
        work.render(next);
        done = next;
    }
}

}  // namespace fbtrace::tools

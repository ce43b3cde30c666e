// MpiExchange: the tile exchange of fbtrace-mpi on MPI (docs/distributed.md). Only
// fbtrace-mpi links MPI; plain fbtrace never loads it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/tile_exchange.h"

namespace fbtrace::tools {

class MpiExchange final : public render::TileExchange {
  public:
    /// Initialises MPI (MPI_THREAD_SERIALIZED: rank 0 schedules on a thread of its own while
    /// its main thread renders). Null with `error` if MPI cannot give that.
    static std::unique_ptr<MpiExchange> start(int* argc, char*** argv, std::string& error);
    ~MpiExchange() override;  // MPI_Finalize

    int rank() const override { return rank_; }
    int ranks() const override { return ranks_; }
    int agree(int exit_code, const std::string& failure,
              std::vector<std::string>& failures) override;
    bool distribute(render::TileWork& work) override;
    [[noreturn]] void abort(int exit_code) override;

  private:
    MpiExchange(int rank, int ranks) : rank_(rank), ranks_(ranks) {}
    bool schedule(render::TileWork& work);
    void serve(render::TileWork& work);

    int rank_ = 0;
    int ranks_ = 1;
};

}  // namespace fbtrace::tools

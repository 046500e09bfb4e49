// Internal: every netCDF call of the process (the GOES-R reader, the CF
// writer, GMT's reads of the GSHHG files) runs on one thread. libnetcdf is
// not thread-safe, so calls from `limbus batch`'s workers must not overlap;
// and HDF5, which libnetcdf switches quiet only on the thread that first
// opens a file, printed its diagnostic stacks ("HDF5-DIAG: Error detected")
// from every other thread for the attributes libnetcdf merely probes.
#pragma once

#include <functional>
#include <optional>
#include <type_traits>
#include <utility>

namespace limbus::internal {

// Runs `task` on the netCDF thread and waits for it (at once when called from
// that thread); its exception, if any, is rethrown here.
void RunOnNetcdfThread(const std::function<void()>& task);

// The same for a task with a result.
template <typename F>
auto OnNetcdfThread(F&& f) -> std::invoke_result_t<F&> {
  using R = std::invoke_result_t<F&>;
  if constexpr (std::is_void_v<R>) {
    RunOnNetcdfThread(f);
  } else {
    std::optional<R> result;
    RunOnNetcdfThread([&] { result.emplace(f()); });
    return std::move(*result);
  }
}

}  // namespace limbus::internal

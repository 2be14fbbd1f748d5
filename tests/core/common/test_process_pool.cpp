#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <set>

#include "core/common/error.h"
#include "core/common/process_pool.h"

namespace geomatch {
namespace {

TEST(ProcessPool, EveryTaskComesBackOnceFromAnotherProcess) {
  const pid_t parent = ::getpid();
  ProcessPool pool(2, [parent](const std::string& task) {
    // Runs in a worker: a different process, which still sees what the parent set up.
    return std::to_string(std::stoi(task) * 2) + (::getpid() != parent ? " child" : " parent");
  });
  for (int i = 0; i < 20; ++i) pool.Submit(std::to_string(i));
  EXPECT_EQ(pool.Pending(), 20);
  std::map<int, std::string> results;
  while (auto r = pool.Next()) {
    EXPECT_FALSE(r->lost);
    EXPECT_TRUE(results.emplace(std::stoi(r->task), r->result).second) << "task " << r->task << " twice";
  }
  ASSERT_EQ(results.size(), 20u);
  for (const auto& [task, result] : results) EXPECT_EQ(result, std::to_string(2 * task) + " child");
  EXPECT_EQ(pool.Pending(), 0);
  EXPECT_FALSE(pool.Next());
}

TEST(ProcessPool, AWorkerThatDiesLosesOnlyItsTask) {
  ProcessPool pool(2, [](const std::string& task) -> std::string {
    if (task == "crash") std::abort();
    return "ok " + task;
  });
  for (const char* t : {"a", "crash", "b", "c", "d"}) pool.Submit(t);
  std::set<std::string> done, lost;
  while (auto r = pool.Next()) (r->lost ? lost : done).insert(r->task);
  EXPECT_EQ(lost, std::set<std::string>{"crash"});
  EXPECT_EQ(done, (std::set<std::string>{"a", "b", "c", "d"}));
  // The pool replaced the worker and goes on.
  pool.Submit("e");
  const auto r = pool.Next();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->result, "ok e");
}

TEST(ProcessPool, NeedsAWorker) {
  EXPECT_THROW(ProcessPool(0, [](const std::string& t) { return t; }), Error);
}

}  // namespace
}  // namespace geomatch

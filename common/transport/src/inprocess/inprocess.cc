// In-process transport: per-topic fan-out inside one process, with the same QoS semantics the DDS
// backends have (request/offered reliability and durability matching, keep-last depth per
// instance, transient-local history for late joiners). Participants with the same domain id and
// partition see each other.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <typeindex>

#include "../backends.h"

namespace swarmtrack::transport::detail {
namespace {

bool Compatible(const Qos& offered, const Qos& requested) {
  const bool rel = offered.reliability == Reliability::kReliable ||
                   requested.reliability == Reliability::kBestEffort;
  const bool dur = offered.durability == Durability::kTransientLocal ||
                   requested.durability == Durability::kVolatile;
  return rel && dur;
}

/// A keep-last-per-key (or keep-all) queue in arrival order.
template <typename T>
class SampleQueue {
 public:
  explicit SampleQueue(Qos qos) : qos_(qos) {}
  void Push(const T& s) {
    const std::uint64_t key = InstanceKey(s);
    if (qos_.history == transport::History::kKeepLast && qos_.depth > 0) {
      std::size_t n = 0;
      for (const auto& e : q_) n += e.first == key ? 1U : 0U;
      if (n >= static_cast<std::size_t>(qos_.depth)) {
        auto it = std::find_if(q_.begin(), q_.end(), [&](const auto& e) { return e.first == key; });
        q_.erase(it);
      }
    }
    q_.emplace_back(key, s);
  }
  bool empty() const { return q_.empty(); }
  std::size_t size() const { return q_.size(); }
  void DrainTo(std::vector<T>& out) {
    for (auto& e : q_) out.push_back(std::move(e.second));
    q_.clear();
  }
  template <typename Fn>
  void ForEach(Fn&& fn) const {
    for (const auto& e : q_) fn(e.second);
  }

 private:
  Qos qos_;
  std::deque<std::pair<std::uint64_t, T>> q_;
};

template <typename T>
struct ReaderCore;
template <typename T>
struct WriterCore;

struct TopicBase {
  virtual ~TopicBase() = default;
  std::mutex mu;
  std::condition_variable matched_cv;
};

template <typename T>
struct Topic : TopicBase {
  std::vector<ReaderCore<T>*> readers;
  std::vector<WriterCore<T>*> writers;
};

template <typename T>
struct ReaderCore {
  ReaderCore(Qos q, std::uint64_t own, bool ignore) : qos(q), owner(own), ignore_own(ignore), queue(q) {}
  Qos qos;
  std::uint64_t owner;  ///< id of the participant that created the reader
  bool ignore_own;    ///< drop samples of writers with the same owner
  std::mutex mu;
  std::condition_variable cv;
  SampleQueue<T> queue;
  void Push(const T& s) {
    {
      std::lock_guard lock(mu);
      queue.Push(s);
    }
    cv.notify_all();
  }
};

template <typename T>
struct WriterCore {
  WriterCore(Qos q, std::uint64_t own) : qos(q), owner(own), history(q) {}
  Qos qos;
  std::uint64_t owner;  ///< id of the participant that created the writer
  SampleQueue<T> history;  // kept only for transient-local (guarded by the topic mutex)
};

struct Bus {
  std::mutex mu;
  std::map<std::string, std::pair<std::type_index, std::shared_ptr<TopicBase>>> topics;
};

std::mutex g_registry_mu;
std::map<std::pair<std::uint32_t, std::string>, std::weak_ptr<Bus>> g_registry;

std::shared_ptr<Bus> GetBus(std::uint32_t domain, const std::string& partition) {
  std::lock_guard lock(g_registry_mu);
  auto& weak = g_registry[{domain, partition}];
  auto bus = weak.lock();
  if (!bus) {
    bus = std::make_shared<Bus>();
    weak = bus;
  }
  return bus;
}

template <typename T>
Result<std::shared_ptr<Topic<T>>> GetTopic(Bus& bus, const std::string& name) {
  std::lock_guard lock(bus.mu);
  auto it = bus.topics.find(name);
  if (it == bus.topics.end()) {
    auto t = std::make_shared<Topic<T>>();
    bus.topics.emplace(name, std::make_pair(std::type_index(typeid(T)), t));
    return t;
  }
  if (it->second.first != std::type_index(typeid(T))) {
    return MakeError(Vendor::kInProcess, "create_topic " + name, -1,
                     "topic exists with another type");
  }
  return std::static_pointer_cast<Topic<T>>(it->second.second);
}

template <typename T>
class InProcWriter final : public WriterBackend<T> {
 public:
  InProcWriter(std::shared_ptr<Bus> bus, std::shared_ptr<Topic<T>> topic, Qos qos, std::uint64_t owner)
      : bus_(std::move(bus)), topic_(std::move(topic)), core_(qos, owner) {
    {
      std::lock_guard lock(topic_->mu);
      topic_->writers.push_back(&core_);
    }
    topic_->matched_cv.notify_all();
  }
  ~InProcWriter() override {
    {
      std::lock_guard lock(topic_->mu);
      std::erase(topic_->writers, &core_);
    }
    topic_->matched_cv.notify_all();
  }
  InProcWriter(const InProcWriter&) = delete;
  InProcWriter& operator=(const InProcWriter&) = delete;

  Status Write(const T& sample) override {
    std::lock_guard lock(topic_->mu);
    if (core_.qos.durability == Durability::kTransientLocal) core_.history.Push(sample);
    for (ReaderCore<T>* r : topic_->readers) {
      if (r->ignore_own && r->owner == core_.owner) continue;
      if (Compatible(core_.qos, r->qos)) r->Push(sample);
    }
    return {};
  }
  Result<std::size_t> Matched() override {
    std::lock_guard lock(topic_->mu);
    return CountLocked();
  }
  Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(topic_->mu);
    return topic_->matched_cv.wait_for(lock, ClampTimeout(timeout),
                                       [&] { return CountLocked() >= count; });
  }

 private:
  std::size_t CountLocked() const {
    return static_cast<std::size_t>(std::count_if(
        topic_->readers.begin(), topic_->readers.end(),
        [&](const ReaderCore<T>* r) { return Compatible(core_.qos, r->qos); }));
  }
  std::shared_ptr<Bus> bus_;
  std::shared_ptr<Topic<T>> topic_;
  WriterCore<T> core_;
};

template <typename T>
class InProcReader final : public ReaderBackend<T> {
 public:
  InProcReader(std::shared_ptr<Bus> bus, std::shared_ptr<Topic<T>> topic, Qos qos, std::uint64_t owner,
               bool ignore_own)
      : bus_(std::move(bus)), topic_(std::move(topic)), core_(qos, owner, ignore_own) {
    {
      std::lock_guard lock(topic_->mu);
      topic_->readers.push_back(&core_);
      if (qos.durability == Durability::kTransientLocal) {
        for (WriterCore<T>* w : topic_->writers) {
          if (ignore_own && w->owner == owner) continue;
          if (Compatible(w->qos, qos)) w->history.ForEach([&](const T& s) { core_.Push(s); });
        }
      }
    }
    topic_->matched_cv.notify_all();
  }
  ~InProcReader() override {
    {
      std::lock_guard lock(topic_->mu);
      std::erase(topic_->readers, &core_);
    }
    topic_->matched_cv.notify_all();
  }
  InProcReader(const InProcReader&) = delete;
  InProcReader& operator=(const InProcReader&) = delete;

  Status Take(std::vector<T>& out, std::vector<Rejection>& /*rejected*/) override {
    std::lock_guard lock(core_.mu);
    core_.queue.DrainTo(out);
    return {};
  }
  Result<bool> Wait(std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(core_.mu);
    return core_.cv.wait_for(lock, ClampTimeout(timeout), [&] { return !core_.queue.empty(); });
  }
  Result<bool> WaitFor(std::size_t count, std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(core_.mu);
    const std::size_t want = std::max<std::size_t>(count, 1);
    core_.cv.wait_for(lock, ClampTimeout(timeout), [&] { return core_.queue.size() >= want; });
    return !core_.queue.empty();
  }
  Result<std::size_t> Matched() override {
    std::lock_guard lock(topic_->mu);
    return CountLocked();
  }
  Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(topic_->mu);
    return topic_->matched_cv.wait_for(lock, ClampTimeout(timeout),
                                       [&] { return CountLocked() >= count; });
  }

 private:
  std::size_t CountLocked() const {
    return static_cast<std::size_t>(std::count_if(
        topic_->writers.begin(), topic_->writers.end(),
        [&](const WriterCore<T>* w) { return Compatible(w->qos, core_.qos); }));
  }
  std::shared_ptr<Bus> bus_;
  std::shared_ptr<Topic<T>> topic_;
  ReaderCore<T> core_;
};

class InProcParticipant final : public ParticipantBackend {
 public:
  explicit InProcParticipant(std::shared_ptr<Bus> bus) : bus_(std::move(bus)), id_(NextId()) {}
  Vendor vendor() const override { return Vendor::kInProcess; }

  Result<std::unique_ptr<EndpointBackend>> CreateWriter(MessageKind kind,
                                                        const EndpointSpec& spec) override {
    return VisitKind(kind, [&](auto tag) -> Result<std::unique_ptr<EndpointBackend>> {
      using T = typename decltype(tag)::type;
      auto topic = GetTopic<T>(*bus_, spec.topic);
      if (!topic.ok()) return topic.error();
      return std::unique_ptr<EndpointBackend>(new InProcWriter<T>(bus_, topic.value(), spec.qos, id_));
    });
  }
  Result<std::unique_ptr<EndpointBackend>> CreateReader(MessageKind kind,
                                                        const EndpointSpec& spec) override {
    return VisitKind(kind, [&](auto tag) -> Result<std::unique_ptr<EndpointBackend>> {
      using T = typename decltype(tag)::type;
      auto topic = GetTopic<T>(*bus_, spec.topic);
      if (!topic.ok()) return topic.error();
      return std::unique_ptr<EndpointBackend>(new InProcReader<T>(bus_, topic.value(), spec.qos, id_,
                                                                   spec.ignore_own_participant));
    });
  }

 private:
  static std::uint64_t NextId() {
    static std::atomic<std::uint64_t> next{1};
    return next.fetch_add(1);
  }
  std::shared_ptr<Bus> bus_;
  std::uint64_t id_;
};

}  // namespace

Result<std::unique_ptr<ParticipantBackend>> MakeInProcessBackend(const TransportOptions& options) {
  return std::unique_ptr<ParticipantBackend>(
      new InProcParticipant(GetBus(options.domain_id, options.partition)));
}

}  // namespace swarmtrack::transport::detail

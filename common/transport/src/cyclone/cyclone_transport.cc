// Cyclone DDS 0.10 backend (C API; Debian has no Cyclone C++ binding). Every dds_return_t < 0
// becomes a TransportError here; conversion to and from the idlc types is in convert.cc.
//
// The domain is created explicitly with a generated XML configuration (CycloneConfigXml), so 50+
// participants per host discover each other without any user configuration (CYCLONEDDS_URI is
// not consulted for domains created this way).

#include <dds/dds.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>

#include "../backends.h"
#include "convert.h"

namespace swarmtrack::transport::detail {
namespace {

TransportError CddsError(std::string op, dds_return_t rc) {
  return MakeError(Vendor::kCycloneDds, std::move(op), rc, dds_strretcode(rc));
}

/// Explicitly created domains, shared by every participant of this process in that domain.
struct DomainRegistry {
  std::mutex mu;
  std::map<std::uint32_t, std::pair<dds_entity_t, int>> domains;  // id -> (handle, refs)
};
DomainRegistry& Domains() {
  static DomainRegistry* r = new DomainRegistry();  // never destroyed: used from static dtors
  return *r;
}

Result<dds_entity_t> AcquireDomain(const TransportOptions& options) {
  auto& reg = Domains();
  std::lock_guard lock(reg.mu);
  auto it = reg.domains.find(options.domain_id);
  if (it != reg.domains.end()) {
    ++it->second.second;
    return it->second.first;
  }
  const std::string xml = CycloneConfigXml(options);
  const dds_entity_t d = dds_create_domain(options.domain_id, xml.c_str());
  if (d < 0) return CddsError("create_domain " + std::to_string(options.domain_id), d);
  reg.domains.emplace(options.domain_id, std::make_pair(d, 1));
  return d;
}

void ReleaseDomain(std::uint32_t domain_id) {
  auto& reg = Domains();
  std::lock_guard lock(reg.mu);
  auto it = reg.domains.find(domain_id);
  if (it == reg.domains.end()) return;
  if (--it->second.second == 0) {
    dds_delete(it->second.first);
    reg.domains.erase(it);
  }
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr MakeQos(const Qos& qos) {
  QosPtr q(dds_create_qos());
  dds_qset_reliability(q.get(),
                       qos.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                 : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q.get(), qos.durability == Durability::kTransientLocal
                                   ? DDS_DURABILITY_TRANSIENT_LOCAL
                                   : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), qos.history == History::kKeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                   qos.depth > 0 ? qos.depth : 1);
  if (qos.durability == Durability::kTransientLocal) {
    // What a transient-local writer keeps for a reader that joins (or re-matches) later is the
    // durability-service history in Cyclone (default keep-last 1), not the writer's history as in
    // Fast DDS. Cyclone also counts a newly matched reader as having acknowledged everything written
    // so far, so with depth 1 it answers such a reader's request for the samples before the last
    // with a GAP: a Fast DDS recorder matched late lost every StepDone sample of a Cyclone writer
    // but the last (seen in a capture: heartbeat first = last - 1). The same depth as the history:
    // a late reader gets what the history holds, on either vendor.
    dds_qset_durability_service(
        q.get(), 0, qos.history == History::kKeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
        qos.depth > 0 ? qos.depth : 1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  // Explicit (the Cyclone default is already unlimited; Fast DDS's is 10 instances, see there).
  dds_qset_resource_limits(q.get(), DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

/// Owns the participant (and a reference to its domain); shared by every endpoint.
struct Core {
  std::uint32_t domain_id = 0;
  bool has_domain = false;
  dds_entity_t participant = 0;
  dds_entity_t publisher = 0;
  dds_entity_t subscriber = 0;
  dds_instance_handle_t participant_handle = 0;  ///< to recognise own writers
  bool bind_senders = false;                     ///< SecurityOptions::bind_senders
  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;
  ~Core() {
    if (participant > 0) dds_delete(participant);
    if (has_domain) ReleaseDomain(domain_id);
  }
};

/// Waits on an entity's status condition until `count_fn() >= count`.
template <typename CountFn>
Result<bool> WaitStatus(dds_entity_t waitset, std::size_t count, std::chrono::nanoseconds timeout,
                        CountFn&& count_fn, const std::string& op) {
  const auto deadline = std::chrono::steady_clock::now() + ClampTimeout(timeout);
  for (;;) {
    Result<std::size_t> n = count_fn();
    if (!n.ok()) return n.error();
    if (n.value() >= count) return true;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    const dds_return_t rc = dds_waitset_wait(
        waitset, nullptr, 0,
        static_cast<dds_duration_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(left).count()));
    if (rc < 0) return CddsError(op, rc);
  }
}

template <typename T>
class CddsWriter final : public WriterBackend<T> {
 public:
  CddsWriter(std::shared_ptr<Core> core, std::string topic)
      : core_(std::move(core)), topic_(std::move(topic)) {}
  ~CddsWriter() override {
    if (waitset_ > 0) dds_delete(waitset_);
    if (writer_ > 0) dds_delete(writer_);
  }
  CddsWriter(const CddsWriter&) = delete;
  CddsWriter& operator=(const CddsWriter&) = delete;

  Status Init(dds_entity_t topic, const Qos& qos) {
    QosPtr q = MakeQos(qos);
    writer_ = dds_create_writer(core_->publisher, topic, q.get(), nullptr);
    if (writer_ < 0) return CddsError("create_writer " + topic_, writer_);
    dds_return_t rc = dds_set_status_mask(writer_, DDS_PUBLICATION_MATCHED_STATUS);
    if (rc < 0) return CddsError("set_status_mask " + topic_, rc);
    waitset_ = dds_create_waitset(core_->participant);
    if (waitset_ < 0) return CddsError("create_waitset " + topic_, waitset_);
    rc = dds_waitset_attach(waitset_, writer_, writer_);
    if (rc < 0) return CddsError("waitset_attach " + topic_, rc);
    return {};
  }

  Status Write(const T& sample) override {
    typename cyclone::Wire<T>::Type wire{};
    std::string why;
    if (!cyclone::ToWire(sample, wire, &why)) {
      return MakeError(Vendor::kCycloneDds, "write " + topic_, -1, why);
    }
    const dds_return_t rc = dds_write(writer_, &wire);
    if (rc < 0) return CddsError("write " + topic_, rc);
    return {};
  }
  Result<std::size_t> Matched() override {
    dds_publication_matched_status_t st{};
    const dds_return_t rc = dds_get_publication_matched_status(writer_, &st);
    if (rc < 0) return CddsError("get_publication_matched_status " + topic_, rc);
    return static_cast<std::size_t>(st.current_count);
  }
  Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) override {
    return WaitStatus(waitset_, count, timeout, [&] { return Matched(); }, "wait matched " + topic_);
  }
  Result<bool> WaitForAcknowledgments(std::chrono::nanoseconds timeout) override {
    const dds_return_t rc = dds_wait_for_acks(writer_, static_cast<dds_duration_t>(ClampTimeout(timeout).count()));
    if (rc == DDS_RETCODE_OK) return true;
    if (rc == DDS_RETCODE_TIMEOUT) return false;
    return CddsError("wait_for_acks " + topic_, rc);
  }

 private:
  std::shared_ptr<Core> core_;
  std::string topic_;
  dds_entity_t writer_ = 0;
  dds_entity_t waitset_ = 0;
};

/// The reader drains Cyclone in its data-available listener (run by the receive thread, Cyclone
/// delivering synchronously) into a queue of converted samples and wakes a waiting application
/// thread only once the queue holds as many samples as it asked for (WaitFor). Measured (consensus
/// rounds, 5 processes on 2 cores): a wake-up per sample (a waitset on a read condition) was a
/// context switch per sample per receiver and a large part of a round's CPU; one wake-up per round
/// is enough when the application knows how many packets it is waiting for.
template <typename T>
class CddsReader final : public ReaderBackend<T> {
 public:
  CddsReader(std::shared_ptr<Core> core, std::string topic, bool ignore_own)
      : core_(std::move(core)), topic_(std::move(topic)), ignore_own_(ignore_own) {}
  ~CddsReader() override {
    if (match_ws_ > 0) dds_delete(match_ws_);
    if (reader_ > 0) dds_delete(reader_);  // returns once no listener call is running any more
  }
  CddsReader(const CddsReader&) = delete;
  CddsReader& operator=(const CddsReader&) = delete;

  Status Init(dds_entity_t topic, const Qos& qos) {
    QosPtr q = MakeQos(qos);
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, &CddsReader::OnDataAvailable);
    // The listener may run before dds_create_reader returns: it uses the entity it is given.
    reader_ = dds_create_reader(core_->subscriber, topic, q.get(), listener);
    dds_delete_listener(listener);
    if (reader_ < 0) return CddsError("create_reader " + topic_, reader_);
    dds_return_t rc = dds_set_status_mask(reader_, DDS_SUBSCRIPTION_MATCHED_STATUS);
    if (rc < 0) return CddsError("set_status_mask " + topic_, rc);
    match_ws_ = dds_create_waitset(core_->participant);
    if (match_ws_ < 0) return CddsError("create_waitset " + topic_, match_ws_);
    rc = dds_waitset_attach(match_ws_, reader_, reader_);
    if (rc < 0) return CddsError("waitset_attach " + topic_, rc);
    return {};
  }

  Status Take(std::vector<T>& out, std::vector<Rejection>& rejected) override {
    std::vector<SampleMeta> meta;
    return TakeWithMeta(out, meta, rejected);
  }
  Status TakeWithMeta(std::vector<T>& out, std::vector<SampleMeta>& meta, std::vector<Rejection>& rejected) override {
    std::lock_guard lock(mu_);
    Status st = DrainLocked(reader_);  // whatever the listener has not drained yet
    meta.resize(out.size());
    if (out.empty() && rejected.empty()) {
      out.swap(queue_);
      meta.swap(queue_meta_);
      rejected.swap(rejected_);
    } else {
      for (auto& s : queue_) out.push_back(std::move(s));
      for (const auto& m : queue_meta_) meta.push_back(m);
      for (auto& r : rejected_) rejected.push_back(std::move(r));
      queue_.clear();
      rejected_.clear();
    }
    queue_meta_.clear();
    if (!st.ok()) return st;
    if (!drain_status_.ok()) {
      const TransportError e = drain_status_.error();
      drain_status_ = Status::Ok();
      return e;
    }
    return {};
  }
  Result<bool> Wait(std::chrono::nanoseconds timeout) override { return WaitFor(1, timeout); }
  Result<bool> WaitFor(std::size_t count, std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(mu_);
    want_ = std::max<std::size_t>(count, 1);
    cv_.wait_for(lock, ClampTimeout(timeout), [&] { return Available() >= want_; });
    want_ = 1;
    if (Available() == 0) {
      // Nothing the listener has handed over: drain here too, in case data arrived in a way that
      // did not call the listener (it must not be stranded until the next arrival).
      Status st = DrainLocked(reader_);
      if (!st.ok()) return st.error();
    }
    return Available() > 0;
  }
  Result<std::size_t> Matched() override {
    dds_subscription_matched_status_t st{};
    const dds_return_t rc = dds_get_subscription_matched_status(reader_, &st);
    if (rc < 0) return CddsError("get_subscription_matched_status " + topic_, rc);
    return static_cast<std::size_t>(st.current_count);
  }
  Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) override {
    return WaitStatus(match_ws_, count, timeout, [&] { return Matched(); }, "wait matched " + topic_);
  }

 private:
  static void OnDataAvailable(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CddsReader*>(arg);
    bool wake = false;
    {
      std::lock_guard lock(self->mu_);
      Status st = self->DrainLocked(reader);
      if (!st.ok()) self->drain_status_ = st;
      wake = self->Available() >= self->want_ || !st.ok();
    }
    if (wake) self->cv_.notify_all();
  }

  std::size_t Available() const { return queue_.size() + rejected_.size(); }

  /// Takes every sample from Cyclone into queue_ / rejected_ (mu_ held).
  Status DrainLocked(dds_entity_t reader) {
    constexpr std::size_t kBatch = 64;
    for (;;) {
      void* buf[kBatch] = {};
      dds_sample_info_t info[kBatch];
      const dds_return_t n = dds_take(reader, buf, info, kBatch, static_cast<std::uint32_t>(kBatch));
      if (n < 0) return CddsError("take " + topic_, n);
      for (dds_return_t i = 0; i < n; ++i) {
        const auto idx = static_cast<std::size_t>(i);
        if (!info[idx].valid_data) continue;
        if (ignore_own_ && FromOwnParticipant(reader, info[idx].publication_handle)) continue;
        const auto* wire = static_cast<const typename cyclone::Wire<T>::Type*>(buf[idx]);
        T neutral;
        std::string why;
        if (cyclone::FromWire(*wire, neutral, &why) &&
            SenderAuthenticated(reader, info[idx].publication_handle, neutral, &why)) {
          queue_.push_back(std::move(neutral));
          queue_meta_.push_back({static_cast<std::uint64_t>(info[idx].publication_handle),
                                 static_cast<std::int64_t>(info[idx].source_timestamp)});
        } else {
          rejected_.push_back({wire->header.sender, why});
        }
      }
      if (n > 0) dds_return_loan(reader, buf, n);
      if (static_cast<std::size_t>(n) < kBatch) break;
    }
    return {};
  }

  /// What this reader knows of a matched writer.
  struct WriterInfo {
    bool own = false;       ///< belongs to this reader's participant
    std::string partition;  ///< its only partition ("" none, "\n" several)
  };
  /// The writer `pub` (cached per writer handle; mu_ held); nullptr if it is gone already (not
  /// cached: decided again next time).
  const WriterInfo* Writer(dds_entity_t reader, dds_instance_handle_t pub) {
    auto it = writers_.find(pub);
    if (it != writers_.end()) return &it->second;
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, pub);
    if (ep == nullptr) return nullptr;
    WriterInfo w;
    w.own = ep->participant_instance_handle == core_->participant_handle;
    std::uint32_t n = 0;
    char** names = nullptr;
    if (ep->qos != nullptr && dds_qget_partition(ep->qos, &n, &names)) {
      w.partition = n == 0 ? std::string() : n == 1 ? std::string(names[0]) : "\n";
      for (std::uint32_t i = 0; i < n; ++i) dds_free(names[i]);
      dds_free(names);
    }
    dds_builtintopic_free_endpoint(ep);
    return &writers_.emplace(pub, std::move(w)).first->second;
  }
  bool FromOwnParticipant(dds_entity_t reader, dds_instance_handle_t pub) {
    const WriterInfo* w = Writer(reader, pub);
    return w != nullptr && w->own;
  }
  /// With SecurityOptions::bind_senders: the sample's header.sender is the one its (authenticated)
  /// writer's partition is bound to (mu_ held).
  bool SenderAuthenticated(dds_entity_t reader, dds_instance_handle_t pub, const T& sample, std::string* why) {
    if (!core_->bind_senders) return true;
    const WriterInfo* w = Writer(reader, pub);
    if (w == nullptr) {
      *why = "writer not matched: its partition (the authenticated sender) is unknown";
      return false;
    }
    if (w->own) return true;
    return SenderMatchesPartition(sample.header.sender, w->partition, why);
  }

  std::shared_ptr<Core> core_;
  std::string topic_;
  bool ignore_own_;
  std::mutex mu_;                 ///< guards everything below (listener thread and application)
  std::condition_variable cv_;    ///< with mu_: the listener queued at least want_ samples
  std::size_t want_ = 1;          ///< samples a waiting WaitFor() needs before it is woken
  std::vector<T> queue_;          ///< drained and converted, not taken yet
  std::vector<SampleMeta> queue_meta_;  ///< publication handle and source timestamp of each queue_ sample
  std::vector<Rejection> rejected_;
  Status drain_status_;           ///< the listener's last vendor error (reported by Take())
  std::map<dds_instance_handle_t, WriterInfo> writers_;
  dds_entity_t reader_ = 0;
  dds_entity_t match_ws_ = 0;
};

/// The builtin plugins (they ship in libddsc0debian's plugin folder and load by these names) with
/// `files`, as participant properties (the domain's XML is shared by every participant of a process).
void AddSecurityProperties(const SecurityFiles& files, dds_qos_t* q) {
  auto uri = [](const std::string& path) { return "file:" + std::filesystem::absolute(path).string(); };
  dds_qset_prop(q, "dds.sec.auth.library.path", "dds_security_auth");
  dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(q, "dds.sec.auth.identity_ca", uri(files.identity_ca).c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", uri(files.identity_certificate).c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", uri(files.private_key).c_str());
  // Cyclone's own name for the CRL (libdds_security_auth reads it; there is no dds.sec.* one).
  if (!files.identity_crl.empty()) dds_qset_prop(q, "org.eclipse.cyclonedds.sec.auth.crl", uri(files.identity_crl).c_str());
  dds_qset_prop(q, "dds.sec.access.library.path", "dds_security_ac");
  dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(q, "dds.sec.access.permissions_ca", uri(files.permissions_ca).c_str());
  dds_qset_prop(q, "dds.sec.access.governance", uri(files.governance).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", uri(files.permissions).c_str());
  dds_qset_prop(q, "dds.sec.crypto.library.path", "dds_security_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
}

class CddsParticipant final : public ParticipantBackend {
 public:
  explicit CddsParticipant(TransportOptions options)
      : options_(std::move(options)), core_(std::make_shared<Core>()) {}

  Vendor vendor() const override { return Vendor::kCycloneDds; }

  Status Init() {
    // Cyclone refuses a topic name with any other character (dds_create_topic: BAD_PARAMETER, at the
    // first endpoint, where a service only said "endpoint creation failed"); Fast DDS takes them,
    // so a prefix such as "run-1/" worked on Fast DDS and failed only on a mixed swarm's Cyclone side.
    const std::string& prefix = options_.topic_prefix;
    const auto bad = std::find_if(prefix.begin(), prefix.end(), [](char c) {
      return !(std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/');
    });
    if (bad != prefix.end() || (!prefix.empty() && std::isdigit(static_cast<unsigned char>(prefix[0])) != 0)) {
      return MakeError(
          Vendor::kCycloneDds, "create_participant", -1,
          "topic prefix '" + prefix +
              "': Cyclone DDS topic names take only letters, digits, '_' and '/', not starting with a digit");
    }
    auto domain = AcquireDomain(options_);
    if (!domain.ok()) return domain.error();
    core_->domain_id = options_.domain_id;
    core_->has_domain = true;
    QosPtr pq(dds_create_qos());
    if (options_.security) AddSecurityProperties(options_.security->files, pq.get());
    core_->participant = dds_create_participant(options_.domain_id, pq.get(), nullptr);
    if (core_->participant < 0) {
      const dds_return_t rc = core_->participant;
      core_->participant = 0;
      return CddsError("create_participant", rc);
    }
    if (const dds_return_t rc = dds_get_instance_handle(core_->participant, &core_->participant_handle); rc < 0) {
      return CddsError("get_instance_handle participant", rc);
    }
    QosPtr pub_q(dds_create_qos());
    QosPtr sub_q(dds_create_qos());
    if (options_.security) {
      // Writers in the identity's own partition (the only one its permissions allow), readers in all.
      dds_qset_partition1(pub_q.get(), options_.security->writer_partition.c_str());
      dds_qset_partition1(sub_q.get(), "*");
      core_->bind_senders = options_.security->bind_senders;
    } else if (!options_.partition.empty()) {
      dds_qset_partition1(pub_q.get(), options_.partition.c_str());
      dds_qset_partition1(sub_q.get(), options_.partition.c_str());
    }
    core_->publisher = dds_create_publisher(core_->participant, pub_q.get(), nullptr);
    if (core_->publisher < 0) return CddsError("create_publisher", core_->publisher);
    core_->subscriber = dds_create_subscriber(core_->participant, sub_q.get(), nullptr);
    if (core_->subscriber < 0) return CddsError("create_subscriber", core_->subscriber);
    return {};
  }

  Result<std::unique_ptr<EndpointBackend>> CreateWriter(MessageKind kind,
                                                        const EndpointSpec& spec) override {
    return VisitKind(kind, [&](auto tag) -> Result<std::unique_ptr<EndpointBackend>> {
      using T = typename decltype(tag)::type;
      auto topic = GetTopic<T>(spec.topic);
      if (!topic.ok()) return topic.error();
      auto w = std::make_unique<CddsWriter<T>>(core_, spec.topic);
      Status st = w->Init(topic.value(), spec.qos);
      if (!st.ok()) return st.error();
      return std::unique_ptr<EndpointBackend>(std::move(w));
    });
  }
  Result<std::unique_ptr<EndpointBackend>> CreateReader(MessageKind kind,
                                                        const EndpointSpec& spec) override {
    return VisitKind(kind, [&](auto tag) -> Result<std::unique_ptr<EndpointBackend>> {
      using T = typename decltype(tag)::type;
      auto topic = GetTopic<T>(spec.topic);
      if (!topic.ok()) return topic.error();
      auto r = std::make_unique<CddsReader<T>>(core_, spec.topic, spec.ignore_own_participant);
      Status st = r->Init(topic.value(), spec.qos);
      if (!st.ok()) return st.error();
      return std::unique_ptr<EndpointBackend>(std::move(r));
    });
  }

 private:
  template <typename T>
  Result<dds_entity_t> GetTopic(const std::string& name) {
    std::lock_guard lock(mu_);
    const dds_topic_descriptor_t* desc = cyclone::Wire<T>::Descriptor();
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second.second != desc) {
        return MakeError(Vendor::kCycloneDds, "create_topic " + name, -1,
                         std::string("topic exists with type ") + it->second.second->m_typename);
      }
      return it->second.first;
    }
    const dds_entity_t t = dds_create_topic(core_->participant, desc, name.c_str(), nullptr, nullptr);
    if (t < 0) return CddsError("create_topic " + name, t);
    topics_.emplace(name, std::make_pair(t, desc));
    return t;
  }

  TransportOptions options_;
  std::shared_ptr<Core> core_;
  std::mutex mu_;
  std::map<std::string, std::pair<dds_entity_t, const dds_topic_descriptor_t*>> topics_;
};

}  // namespace

Result<std::unique_ptr<ParticipantBackend>> MakeCycloneBackend(const TransportOptions& options) {
  auto p = std::make_unique<CddsParticipant>(options);
  Status st = p->Init();
  if (!st.ok()) return st.error();
  return std::unique_ptr<ParticipantBackend>(std::move(p));
}

}  // namespace swarmtrack::transport::detail

// magtensor-bench-pipeline: the suite's real-time path against the middleware's own floor.
//
// For each transport (shared memory, UDP loopback) and rate (10 Hz, 100 Hz, 1 kHz, then
// rising until samples are lost), two pipelines carry the same types with the same QoS
// profiles (deploy/qos/magtensor.xml: *_10hz, *_100hz, *_1khz by rate):
//   bare:  writer (plain Fast DDS, RawArraySample + NavigationState) -> relay (plain Fast DDS,
//          RawArraySample in, TensorSample out, no arithmetic) -> probe
//   suite: feeder (text lines on a pipe) -> magtensor-acquisition (stream source)
//          -> magtensor-compensation -> probe
// The probe (plain Fast DDS) takes tensors and measures latency = reception wall clock -
// the sample's timestamp, which the bare writer / the feeder set from the wall clock when
// they hand the sample over (one host, one clock), and latency from publication = reception -
// the first DDS writer's own source timestamp of the raw sample (a best-effort tap reader in
// the probe, on both paths, up to 1 kHz): the "publication to reception", which leaves out the
// suite's feeder -> pipe -> acquisition hop that the bare writer does not have. The goals are
// judged on the latter. CPU per sample and peak RSS come from /proc of each process (CPU
// summed over threads from schedstat: per sample from the first sample to the end of the
// drain; % of a core while the samples flow; peak RSS = VmHWM).
//
// usage: magtensor-bench-pipeline [--out FILE.json] [--markdown FILE.md] [--seconds S] [--domain D] [--bin DIR]
//        [--qos FILE] [--scenario FILE] [--transports shm,udp] [--rates 10,100,1000]
//        [--max-rates 2000,5000,...|none] (quick A/B runs: --rates 1000 --max-rates none)
// Internal roles (started by the benchmark itself): writer, relay, probe.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>

#include "sensorPubSubTypes.h"
#include "tensorPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

std::int64_t wallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

[[noreturn]] void die(const std::string& m) {
  std::cerr << "magtensor-bench-pipeline: " << m << std::endl;
  std::exit(1);
}

std::string profileFor(const std::string& kind, double rate) {
  return kind + (rate <= 10 ? "_10hz" : rate <= 100 ? "_100hz" : "_1khz");
}

// ---- plain Fast DDS roles ---------------------------------------------------------------

struct Dds {
  Dds(const std::string& qos, int domain, const std::string& participant_profile) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    if (f->load_XML_profiles_file(qos) != ReturnCode_t::RETCODE_OK) die("cannot load " + qos);
    p = f->create_participant_with_profile(domain, participant_profile);
    if (!p) die("no participant from profile " + participant_profile);
    pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Dds() {
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  }
  fdds::Topic* topic(const std::string& name, fdds::TypeSupport t) {
    t.register_type(p);
    return p->create_topic(name, t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  fdds::DomainParticipant* p;
  fdds::Publisher* pub;
  fdds::Subscriber* sub;
};

struct MatchCounter : fdds::DataWriterListener, fdds::DataReaderListener {
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched = s.current_count;
  }
  std::atomic<int> matched{0};
};

// Writer: waits for "go" on stdin, then publishes N samples at the rate with absolute deadlines.
int roleWriter(const std::string& qos, int domain, const std::string& pp, double rate, long n, int raw_readers) {
  Dds d(qos, domain, pp);
  MatchCounter ml;
  auto* raw = d.pub->create_datawriter_with_profile(
      d.topic("magtensor/raw_array_sample", fdds::TypeSupport(new magtensor::msg::RawArraySamplePubSubType())),
      profileFor("sensor", rate), &ml, fdds::StatusMask::publication_matched());
  auto* nav = d.pub->create_datawriter_with_profile(
      d.topic("magtensor/navigation", fdds::TypeSupport(new magtensor::msg::NavigationStatePubSubType())),
      profileFor("sensor", rate));
  if (!raw || !nav) die("writer: no DataWriter");
  // Every raw reader (the relay's, and the probe's tap if any), as the acquisition waits for them.
  for (int i = 0; i < 600 && ml.matched < raw_readers && !g_stop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::cerr << "event=writer_ready raw_readers=" << ml.matched << std::endl;
  std::string go;
  std::getline(std::cin, go);
  magtensor::msg::RawArraySample s;
  magtensor::msg::NavigationState v;
  s.array_id(1);
  v.array_id(1);
  v.attitude().w(1.0);
  const auto t0 = Clock::now();
  for (long i = 0; i < n && !g_stop; ++i) {
    std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(static_cast<std::int64_t>(i * 1e9 / rate)));
    const std::int64_t now = wallNs();
    s.sequence_number(i);
    s.timestamp_ns(now);
    for (int k = 0; k < 4; ++k) {
      s.raw()[k].x(20000.0 + k + 1e-3 * i);
      s.raw()[k].y(1000.0 + 2 * k);
      s.raw()[k].z(45000.0 - 3 * k);
    }
    v.sequence_number(i);
    v.timestamp_ns(now);
    raw->write(&s);
    nav->write(&v);
  }
  std::cerr << "event=writer_done" << std::endl;
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return 0;
}

// Relay: RawArraySample in, TensorSample out (sequence and timestamp copied), in the listener.
struct Relay : fdds::DataReaderListener {
  void on_data_available(fdds::DataReader* r) override {
    magtensor::msg::RawArraySample s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      t.array_id(s.array_id());
      t.sequence_number(s.sequence_number());
      t.source_timestamp_ns(s.timestamp_ns());
      t.compensation_timestamp_ns(wallNs());
      w->write(&t);
    }
  }
  fdds::DataWriter* w = nullptr;
  magtensor::msg::TensorSample t;
};

int roleRelay(const std::string& qos, int domain, const std::string& pp, double rate) {
  Dds d(qos, domain, pp);
  Relay relay;
  relay.w = d.pub->create_datawriter_with_profile(
      d.topic("magtensor/tensor", fdds::TypeSupport(new magtensor::msg::TensorSamplePubSubType())),
      profileFor("tensor", rate));
  auto* r = d.sub->create_datareader_with_profile(
      d.topic("magtensor/raw_array_sample", fdds::TypeSupport(new magtensor::msg::RawArraySamplePubSubType())),
      profileFor("sensor", rate), &relay, fdds::StatusMask::data_available());
  if (!relay.w || !r) die("relay: no endpoints");
  std::cerr << "event=relay_ready" << std::endl;
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  r->set_listener(nullptr);
  return 0;
}

// Probe: takes tensors, records latency per sequence; prints one JSON line at SIGTERM.
// It also taps the raw samples (a best-effort reader of the source's writer, the same on both
// paths): their SampleInfo.source_timestamp is the moment the first DDS writer (bare writer /
// magtensor-acquisition) published the sample, Fast DDS's own stamp taken inside write(). So
// "from publication" excludes what happens before the first DDS write (the suite's feeder ->
// pipe -> acquisition wake-up and parsing), which the bare writer does not have.
struct Probe : fdds::DataReaderListener {
  explicit Probe(long n)
      : latency(static_cast<std::size_t>(n), -1), leg1(static_cast<std::size_t>(n), -1),
        received_ns(static_cast<std::size_t>(n), -1), published_ns(static_cast<std::size_t>(n), -1) {}
  void on_data_available(fdds::DataReader* r) override {
    magtensor::msg::TensorSample t;
    fdds::SampleInfo info;
    while (r->take_next_sample(&t, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = wallNs();
      std::lock_guard<std::mutex> l(m);
      ++received;
      const auto seq = t.sequence_number();
      if (seq < latency.size() && latency[seq] < 0) {
        latency[seq] = now - t.source_timestamp_ns();
        leg1[seq] = t.compensation_timestamp_ns() - t.source_timestamp_ns();
        received_ns[seq] = now;
      }
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    if (s.current_count > 0) std::cerr << "event=probe_matched" << std::endl;
  }
  struct Tap : fdds::DataReaderListener {
    explicit Tap(Probe& p) : probe(p) {}
    void on_data_available(fdds::DataReader* r) override {
      magtensor::msg::RawArraySample s;
      fdds::SampleInfo info;
      while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const auto seq = s.sequence_number();
        std::lock_guard<std::mutex> l(probe.m);
        if (seq < probe.published_ns.size())
          probe.published_ns[seq] = static_cast<std::int64_t>(info.source_timestamp.seconds()) * 1000000000LL +
                                    info.source_timestamp.nanosec();
      }
    }
    void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
      if (s.current_count > 0) std::cerr << "event=tap_matched" << std::endl;
    }
    Probe& probe;
  };
  std::mutex m;
  std::vector<std::int64_t> latency;
  std::vector<std::int64_t> leg1;  // source stamp -> the relay's / compensator's write stamp
  std::vector<std::int64_t> received_ns, published_ns;  // tensor reception, raw DDS publication
  long received = 0;
};

int roleProbe(const std::string& qos, int domain, const std::string& pp, double rate, long n, bool with_tap) {
  Dds d(qos, domain, pp);
  Probe probe(n);
  Probe::Tap tap(probe);
  auto* r = d.sub->create_datareader_with_profile(
      d.topic("magtensor/tensor", fdds::TypeSupport(new magtensor::msg::TensorSamplePubSubType())),
      profileFor("tensor", rate), &probe, fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
  if (!r) die("probe: no reader");
  // The tap: the raw profile made best effort, so the source's writer keeps no reliability
  // state (heartbeats, acknowledgments) for it; it only sends one more copy of each sample.
  fdds::DataReader* tr = nullptr;
  if (with_tap) {
    fdds::DataReaderQos tq;
    if (d.sub->get_datareader_qos_from_profile(profileFor("sensor", rate), tq) != ReturnCode_t::RETCODE_OK)
      die("probe: no reader profile " + profileFor("sensor", rate));
    tq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    tr = d.sub->create_datareader(
        d.topic("magtensor/raw_array_sample", fdds::TypeSupport(new magtensor::msg::RawArraySamplePubSubType())), tq,
        &tap, fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    if (!tr) die("probe: no raw tap reader");
  }
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  r->set_listener(nullptr);
  if (tr) tr->set_listener(nullptr);
  std::lock_guard<std::mutex> l(probe.m);
  std::vector<std::int64_t> got, first, pub;
  for (std::size_t i = 0; i < probe.latency.size(); ++i) {
    if (probe.latency[i] < 0) continue;
    got.push_back(probe.latency[i]), first.push_back(probe.leg1[i]);
    if (probe.published_ns[i] >= 0) pub.push_back(probe.received_ns[i] - probe.published_ns[i]);
  }
  for (auto* v : {&got, &first, &pub}) std::sort(v->begin(), v->end());
  auto q = [](const std::vector<std::int64_t>& v, double p) {
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()))] / 1e3;
  };
  json j{{"received", probe.received}, {"distinct", got.size()}, {"latency_median_us", q(got, 0.5)},
         {"latency_p99_us", q(got, 0.99)}, {"latency_max_us", got.empty() ? 0.0 : got.back() / 1e3},
         {"to_middle_write_median_us", q(first, 0.5)}, {"publication_stamped", pub.size()},
         {"pub_latency_median_us", q(pub, 0.5)}, {"pub_latency_p99_us", q(pub, 0.99)},
         {"pub_latency_max_us", pub.empty() ? 0.0 : pub.back() / 1e3}};
  std::cout << j.dump() << std::endl;
  // Every sample's figures, for looking into a tail (next to the process logs).
  if (const char* f = std::getenv("MAGTENSOR_BENCH_SAMPLES")) {
    std::ofstream out(f);
    out << "sequence,received_ns,latency_ns,from_publication_ns\n";
    for (std::size_t i = 0; i < probe.latency.size(); ++i)
      if (probe.latency[i] >= 0)
        out << i << "," << probe.received_ns[i] << "," << probe.latency[i] << ","
            << (probe.published_ns[i] >= 0 ? probe.received_ns[i] - probe.published_ns[i] : -1) << "\n";
  }
  return 0;
}

// ---- orchestration -----------------------------------------------------------------------

struct Child {
  pid_t pid = -1;
  std::string name, log;
  int stdin_fd = -1;  // write end of its stdin pipe (-1: none)
  std::string out_file;
};

Child spawn(const std::string& name, const std::vector<std::string>& args, const std::string& dir, bool pipe_stdin) {
  Child c;
  c.name = name;
  c.log = dir + "/" + name + ".log";
  c.out_file = dir + "/" + name + ".out";
  int fds[2] = {-1, -1};
  if (pipe_stdin && pipe(fds) != 0) die("pipe");
  c.pid = fork();
  if (c.pid < 0) die("fork");
  if (c.pid == 0) {
    if (name == "probe") setenv("MAGTENSOR_BENCH_SAMPLES", (dir + "/samples.csv").c_str(), 1);
    if (pipe_stdin) {
      dup2(fds[0], 0);
      close(fds[0]);
      close(fds[1]);
    } else {
      int nul = open("/dev/null", O_RDONLY);
      dup2(nul, 0);
    }
    int e = open(c.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int o = open(c.out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(e, 2);
    dup2(o, 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (pipe_stdin) {
    close(fds[0]);
    c.stdin_fd = fds[1];
  }
  return c;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool waitLog(const Child& c, const std::string& pattern, double timeout_s) {
  const std::regex rx(pattern);
  const auto until = Clock::now() + std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  while (Clock::now() < until) {
    if (std::regex_search(slurp(c.log), rx)) return true;
    int st = 0;
    if (waitpid(c.pid, &st, WNOHANG) == c.pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// CPU time (s) of a live process: the sum over its threads of /proc/PID/task/TID/schedstat
// (nanoseconds on a CPU), far finer than the 10 ms ticks of /proc/PID/stat.
double cpuSeconds(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  double total = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] == '.') continue;
      std::istringstream in(slurp(dir + "/" + e->d_name + "/schedstat"));
      double ns = 0;
      if (in >> ns) total += ns * 1e-9;
    }
    closedir(d);
  }
  return total;
}
long peakRssKiB(pid_t pid) {
  std::istringstream in(slurp("/proc/" + std::to_string(pid) + "/status"));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

void stopAll(std::vector<Child>& cs) {
  for (auto& c : cs) {
    if (c.stdin_fd >= 0) close(c.stdin_fd), c.stdin_fd = -1;
    if (c.pid > 0) kill(c.pid, SIGTERM);
  }
  for (auto& c : cs) {
    if (c.pid <= 0) continue;
    for (int i = 0; i < 100; ++i) {
      if (waitpid(c.pid, nullptr, WNOHANG) == c.pid) {
        c.pid = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (c.pid > 0) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, nullptr, 0);
      c.pid = -1;
    }
  }
}

struct Options {
  std::string bin, qos, scenario, out, markdown, work;
  double seconds = 3.0;
  int domain = 74;
  std::vector<std::string> transports{"shm", "udp"};
  std::vector<double> rates{10, 100, 1000};  // always run (the three rates)
  std::vector<double> max_rates{2000, 5000, 10000, 15000, 20000};
};

std::string participantProfile(const std::string& transport) {
  return transport == "shm" ? "magtensor_participant_loopback_shm" : "magtensor_participant_loopback_udp";
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) die("cannot write " + path);
}

std::string line(long i, std::int64_t ts) {
  char b[512];
  std::snprintf(b, sizeof b,
                "1,%ld,%lld,survey,%.3f,1000,45000,%.3f,1002,44997,%.3f,1004,44994,%.3f,1006,44991,0,0,0,1,0,0,0\n", i,
                static_cast<long long>(ts), 20000.0 + 1e-3 * i, 20001.0 + 1e-3 * i, 20002.0 + 1e-3 * i,
                20003.0 + 1e-3 * i);
  return b;
}

// One pipeline at one rate. Returns the figures (or {"error": ...}).
json runOnce(const Options& o, const std::string& path, const std::string& transport, double rate) {
  // p99 of at least 1000 samples (the 10th largest) where the p99 goals are judged (100 Hz and up).
  const long n = std::max(rate >= 100 ? 1000L : 50L, static_cast<long>(std::llround(rate * o.seconds)));
  const std::string pp = participantProfile(transport);
  const std::string self = o.bin + "/magtensor-bench-pipeline";
  const std::string dir = o.work + "/" + path + "-" + transport + "-" + std::to_string(static_cast<long>(rate));
  mkdir(dir.c_str(), 0755);
  const std::string dom = std::to_string(o.domain);
  const std::string r = std::to_string(rate), ns = std::to_string(n);
  // The tap only where the latency goals are judged (10 Hz .. 1 kHz): in the ladder its extra
  // copy of every sample would lower the rate both paths sustain.
  const bool tap = rate <= 1000;
  const std::string readers = tap ? "2" : "1";
  std::vector<Child> cs;
  cs.push_back(spawn("probe", {self, "probe", o.qos, dom, pp, r, ns, tap ? "tap" : "no-tap"}, dir, false));
  Child* source = nullptr;
  Child* middle = nullptr;
  if (path == "bare") {
    cs.push_back(spawn("relay", {self, "relay", o.qos, dom, pp, r}, dir, false));
    cs.push_back(spawn("writer", {self, "writer", o.qos, dom, pp, r, ns, readers}, dir, true));
    middle = &cs[1];
    source = &cs[2];
  } else {
    const std::string common = "  <dds domain=\"" + dom + "\" qos_file=\"" + o.qos + "\" participant_profile=\"" + pp +
                               "\"/>\n  <status period_ms=\"1000\"/>\n  <log level=\"warn\"/>\n";
    writeFile(dir + "/compensation.xml",
              "<magtensor_component type=\"compensation\" name=\"bench-compensation\">\n" + common +
                  "  <topic role=\"raw_sample\" profile=\"" + profileFor("sensor", rate) + "\"/>\n" +
                  "  <topic role=\"tensor\" profile=\"" + profileFor("tensor", rate) + "\"/>\n" +
                  "  <compensation><array id=\"1\" scenario=\"" + o.scenario + "\"/></compensation>\n" +
                  "</magtensor_component>\n");
    writeFile(dir + "/acquisition.xml",
              "<magtensor_component type=\"acquisition\" name=\"bench-acquisition\">\n" + common +
                  "  <topic role=\"raw_sample\" profile=\"" + profileFor("sensor", rate) + "\"/>\n" +
                  "  <topic role=\"navigation\" profile=\"" + profileFor("sensor", rate) + "\"/>\n" +
                  "  <acquisition><source kind=\"stream\" stream=\"stdin\"/>\n" +
                  "    <publish truth=\"false\" wait_for_readers=\"raw_sample=" + readers + "\" reader_wait_ms=\"20000\"/>\n" +
                  "    <at_end exit=\"false\" drain_ms=\"100\"/></acquisition>\n</magtensor_component>\n");
    cs.push_back(spawn("compensation", {o.bin + "/magtensor-compensation", "--config", dir + "/compensation.xml"}, dir,
                       false));
    cs.push_back(spawn("acquisition", {o.bin + "/magtensor-acquisition", "--config", dir + "/acquisition.xml",
                                       "--log-level", "info"},
                       dir, true));
    middle = &cs[1];
    source = &cs[2];
  }
  json res{{"path", path}, {"transport", transport}, {"rate_hz", rate}, {"samples", n}};
  const bool ready = waitLog(cs[0], "event=probe_matched", 30) && (!tap || waitLog(cs[0], "event=tap_matched", 30)) &&
                     (path == "bare" ? waitLog(*source, "event=writer_ready", 30)
                                     : waitLog(*source, "event=readers_matched", 30));
  if (!ready) {
    stopAll(cs);
    res["error"] = "processes did not discover each other (logs in " + dir + ")";
    return res;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the relay's readers settle too
  const double cpu0_src = cpuSeconds(source->pid), cpu0_mid = cpuSeconds(middle->pid);
  const auto t0 = Clock::now();
  if (path == "bare") {
    const char go[] = "go\n";
    if (write(source->stdin_fd, go, 3) != 3) die("writer stdin");
    waitLog(*source, "event=writer_done", o.seconds * 3 + 30);
  } else {
    // The feeder: one line per sample at absolute deadlines, stamped when handed over.
    for (long i = 0; i < n; ++i) {
      std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(static_cast<std::int64_t>(i * 1e9 / rate)));
      const std::string l = line(i, wallNs());
      if (write(source->stdin_fd, l.data(), l.size()) != static_cast<ssize_t>(l.size())) die("acquisition stdin");
    }
  }
  const double send_s = std::chrono::duration<double>(Clock::now() - t0).count();
  // CPU while the samples flow: the load at the stream's rate ("% of a core"); the drain's idle
  // second below would dilute it. Per sample, the drain's repairs and acknowledgments count too.
  const double cpu_src_stream = cpuSeconds(source->pid) - cpu0_src, cpu_mid_stream = cpuSeconds(middle->pid) - cpu0_mid;
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // drain: repairs, queues
  const double window_s = std::chrono::duration<double>(Clock::now() - t0).count();  // of the CPU times
  const double cpu_src = cpuSeconds(source->pid) - cpu0_src, cpu_mid = cpuSeconds(middle->pid) - cpu0_mid;
  const long rss_src = peakRssKiB(source->pid), rss_mid = peakRssKiB(middle->pid), rss_probe = peakRssKiB(cs[0].pid);
  stopAll(cs);
  json probe;
  try {
    std::string out = slurp(cs[0].out_file);
    probe = json::parse(out.substr(0, out.find('\n')));
  } catch (...) {
    res["error"] = "probe printed no result (logs in " + dir + ")";
    return res;
  }
  const long distinct = probe["distinct"];
  res["sent_in_s"] = send_s;
  res["cpu_window_s"] = window_s;
  res["achieved_rate_hz"] = n / send_s;
  res["received"] = distinct;
  res["lost"] = n - distinct;
  res["zero_loss"] = distinct == n && n / send_s >= 0.95 * rate;
  res["latency_median_us"] = probe["latency_median_us"];
  res["latency_p99_us"] = probe["latency_p99_us"];
  res["latency_max_us"] = probe["latency_max_us"];
  res["to_middle_write_median_us"] = probe["to_middle_write_median_us"];
  if (tap) {
    res["publication_stamped"] = probe["publication_stamped"];
    res["pub_latency_median_us"] = probe["pub_latency_median_us"];
    res["pub_latency_p99_us"] = probe["pub_latency_p99_us"];
    res["pub_latency_max_us"] = probe["pub_latency_max_us"];
    if (probe["publication_stamped"].get<long>() < distinct)
      std::printf("note: the tap missed %ld publication stamps (%s %s %.0f Hz)\n",
                  distinct - probe["publication_stamped"].get<long>(), path.c_str(), transport.c_str(), rate);
  }
  const std::string src_name = path == "bare" ? "writer" : "acquisition";
  const std::string mid_name = path == "bare" ? "relay" : "compensation";
  res["processes"] = {
      {src_name, {{"cpu_us_per_sample", 1e6 * cpu_src / n}, {"cpu_percent_of_core", 100 * cpu_src_stream / send_s},
                  {"cpu_percent_of_core_with_drain", 100 * cpu_src / window_s},
                  {"peak_rss_kib", rss_src}}},
      {mid_name, {{"cpu_us_per_sample", 1e6 * cpu_mid / n}, {"cpu_percent_of_core", 100 * cpu_mid_stream / send_s},
                  {"cpu_percent_of_core_with_drain", 100 * cpu_mid / window_s},
                  {"peak_rss_kib", rss_mid}}},
      {"probe", {{"peak_rss_kib", rss_probe}}}};
  return res;
}

double ratio(const json& a, const json& b, const char* k) {
  if (!a.contains(k) || !b.contains(k) || b[k].get<double>() == 0) return NAN;
  return a[k].get<double>() / b[k].get<double>();
}


// The goals (issue 8, "Benchmark"), judged on this run's figures. Latency ratios are
// from publication (the "publication to reception"); the ratios from the hand-over,
// which include the suite's pipe hop, are in the table beside them.
json judgeGoals(const json& all) {
  json rows = json::array();
  auto fmt = [](double v, int prec) {
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", prec, v);
    return std::string(b);
  };
  for (const auto& [tr, m] : all["max_zero_loss"].items()) {
    const double suite = m["suite_max_zero_loss_hz"], bare = m["bare_max_zero_loss_hz"];
    bool ladder = false;  // the rate goals need the rising rates (not run with --max-rates none)
    for (const auto& r : all["runs"]) ladder = ladder || (r["transport"] == tr && r["rate_hz"].get<double>() > 1000);
    if (ladder) rows.push_back({{"transport", tr}, {"goal", "sustained rate with zero loss >= 5000 Hz"},
                    {"figure", fmt(suite, 0) + " Hz"}, {"met", suite >= 5000}});
    if (ladder) rows.push_back({{"transport", tr}, {"goal", "zero-loss rate >= 0.9 of the bare relay's"},
                    {"figure", fmt(suite, 0) + " / " + fmt(bare, 0) + " Hz"}, {"met", bare > 0 && suite >= 0.9 * bare}});
    for (const auto& r : all["runs"]) {
      if (r["transport"] != tr || r["bare"].is_null() || r["suite"].is_null() || r["suite"].contains("error") ||
          r["bare"].contains("error"))
        continue;
      const double rate = r["rate_hz"];
      const std::string at = " at " + fmt(rate, 0) + " Hz";
      if (rate == 100 || rate == 1000) {
        const double med = ratio(r["suite"], r["bare"], "pub_latency_median_us");
        const double p99 = ratio(r["suite"], r["bare"], "pub_latency_p99_us");
        rows.push_back({{"transport", tr}, {"goal", "latency median from publication <= 1.3x bare" + at},
                        {"figure", fmt(med, 2) + "x"}, {"met", med <= 1.3}});
        rows.push_back({{"transport", tr}, {"goal", "latency p99 from publication <= 2x bare" + at},
                        {"figure", fmt(p99, 2) + "x"}, {"met", p99 <= 2.0}});
      }
      if (rate == 1000) {
        const double c = r["suite"]["processes"]["compensation"]["cpu_percent_of_core"];
        const double relay = r["bare"]["processes"]["relay"]["cpu_percent_of_core"];
        rows.push_back({{"transport", tr}, {"goal", "compensation < 5 % of one core" + at},
                        {"figure", fmt(c, 1) + " % (bare relay " + fmt(relay, 1) + " %)"}, {"met", c < 5.0}});
      }
    }
  }
  return rows;
}

// The results table of the README's benchmark page, from the same figures as the JSON.
void writeMarkdown(const std::string& path, const json& all) {
  std::ofstream f(path);
  auto num = [](const json& j, const char* k, int prec = 0) {
    if (j.is_null() || !j.contains(k) || j[k].is_null()) return std::string("—");
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", prec, j[k].get<double>());
    return std::string(b);
  };
  auto rat = [](const json& a, const json& b, const char* k) {
    if (a.is_null() || b.is_null() || !a.contains(k) || !b.contains(k) || b[k].get<double>() == 0)
      return std::string("—");
    char x[32];
    std::snprintf(x, sizeof x, "%.2f", a[k].get<double>() / b[k].get<double>());
    return std::string(x);
  };
  auto proc = [](const json& j, const char* p, const char* k, int prec) {
    if (j.is_null() || !j.contains("processes")) return std::string("—");
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", prec, j["processes"][p][k].get<double>());
    return std::string(b);
  };
  f << "# Real-time path benchmark (magtensor-bench-pipeline)\n\n"
    << "Generated by `build/bin/magtensor-bench-pipeline --out bench.json --markdown FILE` on "
    << all["date_utc"].get<std::string>() << ", host `" << all["host"].get<std::string>() << "`, "
    << all["cpus"].get<unsigned>() << " CPUs (" << all.value("cpu_model", std::string("?"))
    << "), load average " << all["load_average_at_start"].get<std::string>()
    << " at the start: the machine was shared with other work while it ran, so the tails "
       "(p99, max) are noisy; "
    << all["seconds_per_run"].get<double>()
    << " s per run, at least 1000 samples at 100 Hz and above (the p99 is the 10th largest), 50 at 10 Hz.\n\n"
    << "bare = plain Fast DDS writer -> relay (RawArraySample in, TensorSample out, no arithmetic) -> probe; "
       "suite = text lines on a pipe -> magtensor-acquisition -> magtensor-compensation -> probe. Same types, "
       "same QoS profiles (`*_10hz`, `*_100hz`, `*_1khz` by rate). Latency = probe's reception wall clock - "
       "the sample's wall-clock timestamp set when the bare writer / the feeder hands it over (one host, one "
       "clock), in µs; \"from publication\" = the same reception time - the moment the first DDS writer (bare "
       "writer / magtensor-acquisition) published the raw sample (Fast DDS's source timestamp, taken inside "
       "write(); the probe reads it from a best-effort tap on the raw topic, on both paths, at the rates up to "
       "1 kHz only: in the ladder its extra copy of each sample would lower the rate both paths sustain): the issue's "
       "publication -> reception, without the suite's feeder -> pipe -> acquisition hop (a process wake-up and "
       "a parse) that the bare writer, which stamps its own samples, does not have; \"to middle write\" = the same up to the relay's / compensator's write stamp "
       "(TensorSample.compensation_timestamp_ns): the part of the path before the middle process publishes. "
       "CPU µs/sample = CPU time of the process (all threads) from the first sample to 1 s after the last "
       "(the drain: last repairs and acknowledgments), per sample; % of a core = CPU time while the samples "
       "flow (first to last sample) over that time, i.e. the load at the stream's rate. ratio = suite / bare.\n\n";
  f << "| transport | rate (Hz) | lost bare / suite | median µs bare / suite (ratio) | p99 µs bare / suite (ratio) "
       "| max µs bare / suite | median µs from publication bare / suite (ratio) "
       "| p99 µs from publication bare / suite (ratio) | median µs to middle write bare / suite | CPU µs/sample writer / acquisition "
       "| CPU µs/sample relay / compensation | % of a core relay / compensation "
       "| peak RSS MiB writer, relay / acquisition, compensation |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : all["runs"]) {
    const json& b = r["bare"];
    const json& s = r["suite"];
    auto rss = [&](const json& j, const char* a, const char* c) {
      if (j.is_null() || !j.contains("processes")) return std::string("—");
      char x[64];
      std::snprintf(x, sizeof x, "%.1f, %.1f", j["processes"][a]["peak_rss_kib"].get<double>() / 1024,
                    j["processes"][c]["peak_rss_kib"].get<double>() / 1024);
      return std::string(x);
    };
    f << "| " << r["transport"].get<std::string>() << " | " << num(r, "rate_hz") << " | " << num(b, "lost") << " / "
      << num(s, "lost") << " | " << num(b, "latency_median_us") << " / " << num(s, "latency_median_us") << " ("
      << rat(s, b, "latency_median_us") << ") | " << num(b, "latency_p99_us") << " / " << num(s, "latency_p99_us")
      << " (" << rat(s, b, "latency_p99_us") << ") | " << num(b, "latency_max_us") << " / "
      << num(s, "latency_max_us") << " | " << num(b, "pub_latency_median_us") << " / "
      << num(s, "pub_latency_median_us") << " (" << rat(s, b, "pub_latency_median_us") << ") | "
      << num(b, "pub_latency_p99_us") << " / " << num(s, "pub_latency_p99_us") << " ("
      << rat(s, b, "pub_latency_p99_us") << ") | " << num(b, "to_middle_write_median_us") << " / "
      << num(s, "to_middle_write_median_us") << " | " << proc(b, "writer", "cpu_us_per_sample", 1) << " / "
      << proc(s, "acquisition", "cpu_us_per_sample", 1) << " | " << proc(b, "relay", "cpu_us_per_sample", 1) << " / "
      << proc(s, "compensation", "cpu_us_per_sample", 1) << " | "
      << proc(b, "relay", "cpu_percent_of_core", 1) << " / " << proc(s, "compensation", "cpu_percent_of_core", 1)
      << " | " << rss(b, "writer", "relay") << " / "
      << rss(s, "acquisition", "compensation") << " |\n";
  }
  f << "\nHighest rate with zero loss (the ladder stops at its top rate, or at the first loss):\n\n"
    << "| transport | bare (Hz) | suite (Hz) | suite / bare |\n|---|---|---|---|\n";
  for (const auto& [tr, m] : all["max_zero_loss"].items())
    f << "| " << tr << " | " << num(m, "bare_max_zero_loss_hz") << " | " << num(m, "suite_max_zero_loss_hz") << " | "
      << num(m, "ratio", 2) << " |\n";
  f << "\nThe issue's goals judged on this run (latency ratios from publication):\n\n"
    << "| transport | goal | this run | met |\n|---|---|---|---|\n";
  for (const auto& g : all["goals"])
    f << "| " << g["transport"].get<std::string>() << " | " << g["goal"].get<std::string>() << " | "
      << g["figure"].get<std::string>() << " | " << (g["met"].get<bool>() ? "yes" : "**no**") << " |\n";
}

int orchestrate(const Options& o) {
  json all{{"tool", "magtensor-bench-pipeline"}, {"seconds_per_run", o.seconds}, {"runs", json::array()}};
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  all["host"] = host;
  all["cpus"] = std::thread::hardware_concurrency();
  {
    std::istringstream in(slurp("/proc/cpuinfo"));
    std::string l;
    while (std::getline(in, l))
      if (l.rfind("model name", 0) == 0) {
        all["cpu_model"] = l.substr(l.find(':') + 2);
        break;
      }
    std::string la = slurp("/proc/loadavg");
    all["load_average_at_start"] = la.substr(0, la.find(' '));
  }
  all["date_utc"] = [] {
    char b[32];
    std::time_t t = std::time(nullptr);
    std::strftime(b, sizeof b, "%Y-%m-%dT%H:%MZ", std::gmtime(&t));
    return std::string(b);
  }();
  std::printf("%-6s %-8s %-6s | %-22s | %-22s | %-22s | %-22s | %s\n", "trans", "rate_Hz", "", "loss bare/suite",
              "median us bare/suite", "p99 us bare/suite", "from-pub median b/s", "cpu us/sample writer|relay vs acq|comp");
  json summary = json::object();
  for (const auto& tr : o.transports) {
    double best_bare = 0, best_suite = 0;
    std::vector<double> rates = o.rates;
    bool ladder_bare = true, ladder_suite = true;
    for (double mr : o.max_rates) rates.push_back(mr);
    for (double rate : rates) {
      const bool ladder = rate > 1000;
      json b, s;
      if (!ladder || ladder_bare) b = runOnce(o, "bare", tr, rate);
      if (!ladder || ladder_suite) s = runOnce(o, "suite", tr, rate);
      auto ok = [](const json& j) { return !j.is_null() && j.value("zero_loss", false); };
      if (ok(b)) best_bare = std::max(best_bare, rate);
      if (ok(s)) best_suite = std::max(best_suite, rate);
      if (ladder && !ok(b)) ladder_bare = false;
      if (ladder && !ok(s)) ladder_suite = false;
      json pair{{"transport", tr}, {"rate_hz", rate}, {"bare", b}, {"suite", s}};
      if (!b.is_null() && !s.is_null()) {
        pair["ratio_median"] = ratio(s, b, "latency_median_us");
        pair["ratio_p99"] = ratio(s, b, "latency_p99_us");
        pair["ratio_pub_median"] = ratio(s, b, "pub_latency_median_us");
        pair["ratio_pub_p99"] = ratio(s, b, "pub_latency_p99_us");
      }
      all["runs"].push_back(pair);
      auto f = [](const json& j, const char* k) {
        return j.is_null() || !j.contains(k) ? std::string("-") : std::to_string(static_cast<long>(j[k].get<double>()));
      };
      auto cpu = [](const json& j, const char* p) {
        if (j.is_null() || !j.contains("processes")) return std::string("-");
        char b[32];
        std::snprintf(b, sizeof b, "%.1f", j["processes"][p]["cpu_us_per_sample"].get<double>());
        return std::string(b);
      };
      std::printf("%-6s %-8.0f %-6s | %10s / %-9s | %10s / %-9s | %10s / %-9s | %10s / %-9s | %s|%s vs %s|%s\n",
                  tr.c_str(), rate, "", f(b, "lost").c_str(), f(s, "lost").c_str(), f(b, "latency_median_us").c_str(),
                  f(s, "latency_median_us").c_str(), f(b, "latency_p99_us").c_str(), f(s, "latency_p99_us").c_str(),
                  f(b, "pub_latency_median_us").c_str(), f(s, "pub_latency_median_us").c_str(),
                  cpu(b, "writer").c_str(), cpu(b, "relay").c_str(), cpu(s, "acquisition").c_str(),
                  cpu(s, "compensation").c_str());
      std::fflush(stdout);
      if (ladder && !ladder_bare && !ladder_suite) break;
    }
    summary[tr] = {{"bare_max_zero_loss_hz", best_bare}, {"suite_max_zero_loss_hz", best_suite},
                   {"ratio", best_bare > 0 ? best_suite / best_bare : NAN}};
    std::printf("%-6s sustained zero-loss rate: bare %.0f Hz, suite %.0f Hz (ratio %.2f)\n", tr.c_str(), best_bare,
                best_suite, best_bare > 0 ? best_suite / best_bare : NAN);
  }
  all["max_zero_loss"] = summary;
  all["goals"] = judgeGoals(all);
  for (const auto& g : all["goals"])
    std::printf("goal %-4s %-60s %-32s %s\n", g["transport"].get<std::string>().c_str(), g["goal"].get<std::string>().c_str(),
                g["figure"].get<std::string>().c_str(), g["met"].get<bool>() ? "met" : "NOT MET");
  if (!o.markdown.empty()) writeMarkdown(o.markdown, all);
  if (!o.out.empty()) {
    std::ofstream f(o.out);
    f << all.dump(2) << "\n";
    std::printf("JSON: %s\n", o.out.c_str());
  }
  return 0;
}

std::string dirOf(const std::string& p) {
  auto i = p.rfind('/');
  return i == std::string::npos ? "." : p.substr(0, i);
}

}  // namespace

int main(int argc, char** argv) {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  const std::string role = argc > 1 ? argv[1] : "";
  if (role == "writer" && argc == 8)
    return roleWriter(argv[2], std::atoi(argv[3]), argv[4], std::atof(argv[5]), std::atol(argv[6]), std::atoi(argv[7]));
  if (role == "relay" && argc == 6) return roleRelay(argv[2], std::atoi(argv[3]), argv[4], std::atof(argv[5]));
  if (role == "probe" && argc == 8)
    return roleProbe(argv[2], std::atoi(argv[3]), argv[4], std::atof(argv[5]), std::atol(argv[6]),
                     std::string(argv[7]) == "tap");

  Options o;
  char exe[4096] = {0};
  if (readlink("/proc/self/exe", exe, sizeof exe - 1) <= 0) die("no /proc/self/exe");
  o.bin = dirOf(exe);
  o.qos = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/qos/magtensor.xml";
  o.scenario = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/paper.xml";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) die(a + " needs a value");
      return argv[++i];
    };
    auto list = [](const std::string& v) {
      std::vector<std::string> out;
      std::stringstream s(v);
      std::string x;
      while (std::getline(s, x, ',')) out.push_back(x);
      return out;
    };
    if (a == "--out") o.out = val();
    else if (a == "--markdown") o.markdown = val();
    else if (a == "--seconds") o.seconds = std::atof(val().c_str());
    else if (a == "--domain") o.domain = std::atoi(val().c_str());
    else if (a == "--bin") o.bin = val();
    else if (a == "--qos") o.qos = val();
    else if (a == "--scenario") o.scenario = val();
    else if (a == "--transports") o.transports = list(val());
    else if (a == "--rates") {
      o.rates.clear();
      for (const auto& r : list(val())) o.rates.push_back(std::atof(r.c_str()));
    } else if (a == "--max-rates") {
      o.max_rates.clear();
      const std::string v = val();
      if (v != "none")
        for (const auto& r : list(v)) o.max_rates.push_back(std::atof(r.c_str()));
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: magtensor-bench-pipeline [--out FILE.json] [--markdown FILE.md] [--seconds S] [--domain D] [--bin DIR]\n"
                  "       [--qos FILE] [--scenario FILE] [--transports shm,udp] [--rates 10,100,1000]\n"
                  "       [--max-rates 2000,5000,...|none]\n");
      return 0;
    } else die("unknown option " + a);
  }
  if (o.seconds <= 0) die("--seconds must be positive");
  // The components resolve their config's paths from the config's own directory (a temporary
  // one): hand them absolute paths.
  for (auto* f : {&o.qos, &o.scenario}) {
    char* abs = realpath(f->c_str(), nullptr);
    if (!abs) die("cannot open " + *f);
    *f = abs;
    std::free(abs);
  }
  char tmpl[] = "/tmp/magtensor-bench-XXXXXX";
  if (!mkdtemp(tmpl)) die("mkdtemp");
  o.work = tmpl;
  std::printf("work directory (process logs): %s\n", o.work.c_str());
  return orchestrate(o);
}

// Protocol and link figures (not pass/fail): codec throughput for a 320x240 frame, JPEG time,
// and the loopback round trip ImageFrame -> TargetState with its p50/p99.
#include <benchmark/benchmark.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "common/histogram.hpp"
#include "protocol/auth.hpp"
#include "protocol/codec.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/link/link_server.hpp"

namespace {

using namespace alight;
using namespace alight::protocol;
namespace asio = boost::asio;

constexpr int kW = 320, kH = 240;

// A downward view of a floor with a dark square marker, with mild noise: something JPEG
// compresses about as it would a real frame.
std::vector<uint8_t> scene() {
  std::vector<uint8_t> img(kW * kH);
  uint32_t noise = 12345;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      noise = noise * 1664525u + 1013904223u;
      const bool marker = x > 110 && x < 210 && y > 70 && y < 170 && ((x / 12 + y / 12) % 3 != 0);
      const int v = (marker ? 25 : 150 + (x * 3 + y) % 40) + static_cast<int>(noise >> 29);
      img[y * kW + x] = static_cast<uint8_t>(v);
    }
  }
  return img;
}

ImageFrame gray_frame() {
  ImageFrame f;
  f.width = kW;
  f.height = kH;
  f.format = PixelFormat::kGray8;
  f.pose_valid = true;
  f.pixels = scene();
  return f;
}

ImageFrame jpeg_frame() {
  ImageFrame f = gray_frame();
  JpegEncoder enc(85);
  std::vector<uint8_t> jpeg;
  enc.encode_gray(f.pixels, kW, kH, jpeg);
  f.format = PixelFormat::kJpeg;
  f.pixels = jpeg;
  return f;
}

void BM_EncodeFrame(benchmark::State& state, ImageFrame f) {
  std::vector<uint8_t> out;
  for (auto _ : state) {
    out.clear();
    encode_frame(f, 1, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * out.size()));
  state.counters["frame_bytes"] = static_cast<double>(out.size());
}
BENCHMARK_CAPTURE(BM_EncodeFrame, gray8_320x240, gray_frame());
BENCHMARK_CAPTURE(BM_EncodeFrame, jpeg_320x240, jpeg_frame());

// Feeds one whole frame; whether the decoder completed it. The first frame takes several
// calls, while the buffer grows, as on a connection.
bool feed_whole(FrameDecoder& d, std::span<const uint8_t> in) {
  while (true) {
    const auto r = d.feed(in);
    in = in.subspan(r.consumed);
    if (r.status == DecodeStatus::kComplete) return true;
    if (r.status == DecodeStatus::kInvalid || in.empty()) return false;
  }
}

void BM_DecodeFrame(benchmark::State& state, ImageFrame f) {
  const auto bytes = encode_frame(f, 1);
  FrameDecoder decoder;
  Message m;
  for (auto _ : state) {
    if (!feed_whole(decoder, bytes) || decode_message(decoder.frame(), m)) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(m);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK_CAPTURE(BM_DecodeFrame, gray8_320x240, gray_frame());
BENCHMARK_CAPTURE(BM_DecodeFrame, jpeg_320x240, jpeg_frame());

// The signed link's cost: the keyed BLAKE2b tag on send, and its check on receipt.
void BM_EncodeSignedFrame(benchmark::State& state, ImageFrame f) {
  auth::Key key;
  key.fill(3);
  const auth::Context c{static_cast<uint8_t>(Role::kDrone), auth::random_nonce()};
  std::vector<uint8_t> payload, out;
  uint64_t counter = 0;
  for (auto _ : state) {
    payload.clear();
    out.clear();
    encode_payload(f, payload);
    auth::append_signed_frame(key, c, static_cast<uint8_t>(MessageType::kImageFrame), 1, payload, ++counter, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * out.size()));
}
BENCHMARK_CAPTURE(BM_EncodeSignedFrame, gray8_320x240, gray_frame());
BENCHMARK_CAPTURE(BM_EncodeSignedFrame, jpeg_320x240, jpeg_frame());

void BM_DecodeVerifySignedFrame(benchmark::State& state, ImageFrame f) {
  auth::Key key;
  key.fill(3);
  const auth::Context c{static_cast<uint8_t>(Role::kDrone), auth::random_nonce()};
  std::vector<uint8_t> payload, bytes;
  encode_payload(f, payload);
  auth::append_signed_frame(key, c, static_cast<uint8_t>(MessageType::kImageFrame), 1, payload, 1, bytes);
  FrameDecoder decoder;
  Message m;
  for (auto _ : state) {
    uint64_t last = 0;
    if (!feed_whole(decoder, bytes) || auth::verify(key, std::span(&c, 1), decoder.frame(), last) != auth::Verdict::kOk ||
        decode_message(decoder.frame(), m)) {
      state.SkipWithError("decode or verify failed");
    }
    benchmark::DoNotOptimize(m);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK_CAPTURE(BM_DecodeVerifySignedFrame, gray8_320x240, gray_frame());
BENCHMARK_CAPTURE(BM_DecodeVerifySignedFrame, jpeg_320x240, jpeg_frame());

void BM_JpegEncode(benchmark::State& state) {
  const auto img = scene();
  JpegEncoder enc(static_cast<int>(state.range(0)));
  std::vector<uint8_t> out;
  for (auto _ : state) {
    enc.encode_gray(img, kW, kH, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["jpeg_bytes"] = static_cast<double>(out.size());
  state.counters["ratio"] = static_cast<double>(img.size()) / static_cast<double>(out.size());
}
BENCHMARK(BM_JpegEncode)->Arg(75)->Arg(85)->Arg(95)->Unit(benchmark::kMicrosecond);

void BM_JpegDecode(benchmark::State& state) {
  const ImageFrame f = jpeg_frame();
  ImageDecoder dec;
  std::vector<uint8_t> gray;
  for (auto _ : state) {
    if (dec.to_gray(f, gray)) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(gray.data());
  }
}
BENCHMARK(BM_JpegDecode)->Unit(benchmark::kMicrosecond);

// One ImageFrame to a loopback server that answers at once, waiting for each TargetState:
// the link's own latency (encode, two socket hops, decode), without any vision work.
void BM_LoopbackRoundTrip(benchmark::State& state, ImageFrame frame, bool signed_link) {
  auth::Key key;
  key.fill(9);
  common::SteadyClock clock;
  asio::io_context server_io, client_io;
  auto sg = asio::make_work_guard(server_io);
  auto cg = asio::make_work_guard(client_io);
  ServerParams sp;
  sp.bind_address = "127.0.0.1";
  sp.port = 0;
  LinkServer* server_ptr = nullptr;
  LinkServer::Handlers sh;
  sh.on_message = [&](SessionId id, Message&& m) {
    if (const auto* f = std::get_if<ImageFrame>(&m)) {
      TargetState t;
      t.frame_seq = f->frame_seq;
      server_ptr->send(id, t);
    }
  };
  LinkServer server(server_io, sp, clock, Hello{Role::kGroundStation, kProtocolVersion, "", "", "bench"}, sh);
  server_ptr = &server;
  if (signed_link) server.set_key(key);
  server.start();

  std::mutex mu;
  std::condition_variable cv;
  uint32_t answered = 0;
  bool connected = false;
  ClientParams cp;
  cp.port = server.port();
  LinkClient::Handlers ch;
  ch.on_connected = [&](const Hello&) {
    std::lock_guard l(mu);
    connected = true;
    cv.notify_all();
  };
  ch.on_message = [&](Message&& m) {
    if (const auto* t = std::get_if<TargetState>(&m)) {
      std::lock_guard l(mu);
      answered = t->frame_seq;
      cv.notify_all();
    }
  };
  LinkClient client(client_io, cp, clock, Hello{}, ch);
  if (signed_link) client.set_key(key);
  client.start();
  std::thread st([&] { server_io.run(); });
  std::thread ct([&] { client_io.run(); });
  {
    std::unique_lock l(mu);
    cv.wait(l, [&] { return connected; });
  }

  common::DurationHistogram rtt;
  uint32_t seq = 0;
  for (auto _ : state) {
    frame.frame_seq = ++seq;
    const auto t0 = clock.now();
    client.post(frame);
    std::unique_lock l(mu);
    cv.wait(l, [&] { return answered == seq; });
    rtt.add((clock.now() - t0).count());
  }
  state.counters["p50_us"] = static_cast<double>(rtt.quantile(0.5)) / 1e3;
  state.counters["p99_us"] = static_cast<double>(rtt.quantile(0.99)) / 1e3;
  state.counters["max_us"] = static_cast<double>(rtt.max()) / 1e3;

  asio::post(client_io, [&] { client.stop(); cg.reset(); });
  asio::post(server_io, [&] { server.stop(); sg.reset(); });
  ct.join();
  st.join();
}
BENCHMARK_CAPTURE(BM_LoopbackRoundTrip, gray8_320x240, gray_frame(), false)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_LoopbackRoundTrip, jpeg_320x240, jpeg_frame(), false)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_LoopbackRoundTrip, gray8_320x240_signed, gray_frame(), true)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_LoopbackRoundTrip, jpeg_320x240_signed, jpeg_frame(), true)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

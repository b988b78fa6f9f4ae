#include "rpc/stream_outbox.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "glean/v1/simulator.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "gtest/gtest.h"
#include "rpc/grpc_server.h"
#include "rpc/rpc_testing.h"

namespace glean::rpc {
namespace {

using Event = ::glean::v1::DemonstrationEvent;
using testing::LoopbackChannel;

class EventReactor;
using EventOutbox = StreamOutbox<EventReactor, Event>;

constexpr absl::Duration kWait = absl::Seconds(10);

// What one test stream's server side reports back to the test.
struct StreamEvents {
  absl::Notification attached;
  absl::Notification cancelled;
  absl::Notification done;
};

// A write reactor as the daemons write theirs: it only moves the outbox's events to the wire.
class EventReactor final : public grpc::ServerWriteReactor<Event> {
 public:
  EventReactor(std::shared_ptr<EventOutbox> outbox, StreamEvents* events)
      : outbox_(std::move(outbox)), events_(events) {
    outbox_->Attach(this);
  }

  void OnWriteDone(bool ok) override { outbox_->OnWriteDone(ok); }
  void OnCancel() override { events_->cancelled.Notify(); }
  void OnDone() override {
    outbox_->Detach();
    events_->done.Notify();
    delete this;
  }

 private:
  const std::shared_ptr<EventOutbox> outbox_;
  StreamEvents* const events_;
};

// A bidi reactor that answers each step with the frame it names, through the outbox, and
// finishes OK when the client half-closes.
class EchoReactor final
    : public grpc::ServerBidiReactor<glean::v1::EpisodeRequest, glean::v1::EpisodeResponse> {
 public:
  explicit EchoReactor(StreamEvents* events) : events_(events) {
    outbox_.Attach(this);
    outbox_.StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      outbox_.Finish(absl::OkStatus());
      return;
    }
    glean::v1::EpisodeResponse response;
    response.mutable_frame()->set_frame(request_.step().frame());
    outbox_.Push(std::move(response));
    outbox_.StartRead(&request_);
  }
  void OnWriteDone(bool ok) override { outbox_.OnWriteDone(ok); }
  void OnDone() override {
    outbox_.Detach();
    events_->done.Notify();
    delete this;
  }

 private:
  StreamEvents* const events_;
  glean::v1::EpisodeRequest request_;
  StreamOutbox<EchoReactor, glean::v1::EpisodeResponse> outbox_{nullptr};
};

// A Simulator whose GenerateDemonstrations streams what the test pushes into `outbox`, and
// whose RunEpisode echoes steps. One call of each per test.
class OutboxSimulator final : public glean::v1::Simulator::CallbackService {
 public:
  explicit OutboxSimulator(std::shared_ptr<EventOutbox> outbox) : outbox_(std::move(outbox)) {}

  grpc::ServerWriteReactor<Event>* GenerateDemonstrations(
      grpc::CallbackServerContext*, const glean::v1::GenerateDemonstrationsRequest*) override {
    auto* reactor = new EventReactor(outbox_, &events);
    events.attached.Notify();
    return reactor;
  }
  grpc::ServerBidiReactor<glean::v1::EpisodeRequest, glean::v1::EpisodeResponse>* RunEpisode(
      grpc::CallbackServerContext*) override {
    return new EchoReactor(&events);
  }

  StreamEvents events;

 private:
  const std::shared_ptr<EventOutbox> outbox_;
};

Event Progress(int done) {
  Event e;
  e.mutable_progress()->set_done(done);
  return e;
}

Event Demonstration(int index) {
  Event e;
  e.mutable_demonstration()->set_index(index);
  return e;
}

bool IsProgress(const Event& e) { return e.has_progress(); }

// A real server on 127.0.0.1 and one client stream of GenerateDemonstrations.
class StreamOutboxTest : public ::testing::Test {
 protected:
  void Start(std::shared_ptr<EventOutbox> outbox) {
    outbox_ = outbox;
    service_ = std::make_unique<OutboxSimulator>(std::move(outbox));
    absl::StatusOr<std::unique_ptr<GrpcServer>> server =
        GrpcServer::Start(GrpcServerOptions(), {service_.get()});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    stub_ = glean::v1::Simulator::NewStub(LoopbackChannel(server_->port()));
    context_.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  }

  std::unique_ptr<grpc::ClientReader<Event>> Open() {
    auto reader = stub_->GenerateDemonstrations(&context_, {});
    EXPECT_TRUE(service_->events.attached.WaitForNotificationWithTimeout(kWait));
    return reader;
  }

  // Every event until the stream ends (bounded by the call's deadline), then its status.
  grpc::Status ReadAll(grpc::ClientReader<Event>& reader, std::vector<Event>* events) {
    Event e;
    while (events->size() < 10000 && reader.Read(&e)) events->push_back(e);
    return reader.Finish();
  }

  std::shared_ptr<EventOutbox> outbox_;
  std::unique_ptr<OutboxSimulator> service_;
  std::unique_ptr<GrpcServer> server_;
  std::unique_ptr<glean::v1::Simulator::Stub> stub_;
  grpc::ClientContext context_;
};

TEST_F(StreamOutboxTest, WritesEveryMessageInOrderThenFinishesOnceWithTheStatus) {
  Start(std::make_shared<EventOutbox>(nullptr));
  // Two before the reactor exists, three after.
  EXPECT_TRUE(outbox_->Push(Progress(1)));
  EXPECT_TRUE(outbox_->Push(Progress(2)));
  std::unique_ptr<grpc::ClientReader<Event>> reader = Open();
  for (int i = 3; i <= 5; ++i) EXPECT_TRUE(outbox_->Push(Progress(i)));
  EXPECT_TRUE(outbox_->Finish(absl::InvalidArgumentError("count = 0; need 1..5000")));
  EXPECT_FALSE(outbox_->Finish(absl::OkStatus()));
  EXPECT_FALSE(outbox_->Push(Progress(6)));

  std::vector<Event> events;
  const grpc::Status status = ReadAll(*reader, &events);
  ASSERT_EQ(events.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(events[i].progress().done(), i + 1);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "count = 0; need 1..5000");
  EXPECT_TRUE(service_->events.done.WaitForNotificationWithTimeout(kWait));
}

TEST_F(StreamOutboxTest, ASlowReaderGetsItsProgressCoalescedButEveryOtherMessage) {
  // Everything waits before the reactor attaches: the reader is as slow as can be.
  Start(std::make_shared<EventOutbox>(IsProgress, /*max_pending=*/3));
  EXPECT_TRUE(outbox_->Push(Demonstration(0)));
  for (int i = 1; i <= 10; ++i) EXPECT_TRUE(outbox_->Push(Progress(i)));
  EXPECT_TRUE(outbox_->Push(Demonstration(1)));
  EXPECT_TRUE(outbox_->Push(Progress(11)));
  EXPECT_TRUE(outbox_->Finish(absl::OkStatus()));

  std::vector<Event> events;
  const grpc::Status status = ReadAll(*Open(), &events);
  EXPECT_TRUE(status.ok()) << status.error_message();
  // Progress 3..9 were replaced by the newer ones; a demonstration is never replaced.
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[0].demonstration().index(), 0);
  EXPECT_EQ(events[1].progress().done(), 1);
  EXPECT_EQ(events[2].progress().done(), 10);
  EXPECT_EQ(events[3].demonstration().index(), 1);
  EXPECT_EQ(events[4].progress().done(), 11);
}

TEST_F(StreamOutboxTest, WaitWrittenReturnsOnceTheWritesAreDone) {
  Start(std::make_shared<EventOutbox>(nullptr));
  std::unique_ptr<grpc::ClientReader<Event>> reader = Open();
  for (int i = 1; i <= 3; ++i) {
    EXPECT_TRUE(outbox_->Push(Demonstration(i)));
    EXPECT_TRUE(outbox_->WaitWritten());
    Event e;
    ASSERT_TRUE(reader->Read(&e));
    EXPECT_EQ(e.demonstration().index(), i);
  }
  EXPECT_TRUE(outbox_->Finish(absl::OkStatus()));
  std::vector<Event> rest;
  EXPECT_TRUE(ReadAll(*reader, &rest).ok());
  EXPECT_TRUE(rest.empty());
}

TEST_F(StreamOutboxTest, AGoneClientFailsTheWaitAndLaterPushesButTheStreamStillFinishes) {
  Start(std::make_shared<EventOutbox>(nullptr));
  std::unique_ptr<grpc::ClientReader<Event>> reader = Open();
  context_.TryCancel();
  ASSERT_TRUE(service_->events.cancelled.WaitForNotificationWithTimeout(kWait));
  // A write started after the cancel completes not ok; from then on the client is gone.
  EXPECT_TRUE(outbox_->Push(Demonstration(1)));
  EXPECT_FALSE(outbox_->WaitWritten());
  EXPECT_FALSE(outbox_->Push(Demonstration(2)));
  EXPECT_TRUE(outbox_->Finish(absl::OkStatus()));
  EXPECT_TRUE(service_->events.done.WaitForNotificationWithTimeout(kWait));
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

TEST_F(StreamOutboxTest, ConcurrentPushersKeepTheirOrderAndOneOfTwoFinishesWins) {
  Start(std::make_shared<EventOutbox>(nullptr));
  std::unique_ptr<grpc::ClientReader<Event>> reader = Open();
  constexpr int kThreads = 4;
  constexpr int kEach = 50;
  std::vector<std::thread> pushers;
  for (int t = 0; t < kThreads; ++t) {
    pushers.emplace_back([this, t] {
      for (int k = 0; k < kEach; ++k) {
        Event e = Demonstration(t);
        e.mutable_demonstration()->set_grasp_frame(k);
        outbox_->Push(std::move(e));
      }
    });
  }
  for (std::thread& p : pushers) p.join();
  std::atomic<int> won{0};
  std::thread finisher([this, &won] { won += outbox_->Finish(absl::OkStatus()) ? 1 : 0; });
  won += outbox_->Finish(absl::OkStatus()) ? 1 : 0;
  finisher.join();
  EXPECT_EQ(won.load(), 1);

  std::vector<Event> events;
  EXPECT_TRUE(ReadAll(*reader, &events).ok());
  ASSERT_EQ(events.size(), static_cast<size_t>(kThreads * kEach));
  std::vector<int> next(kThreads, 0);
  for (const Event& e : events) {
    const int t = e.demonstration().index();
    ASSERT_GE(t, 0);
    ASSERT_LT(t, kThreads);
    EXPECT_EQ(e.demonstration().grasp_frame(), next[t]++) << "thread " << t;
  }
}

TEST_F(StreamOutboxTest, ABidiStreamReadsOnRequestAndFinishesAfterItsAnswers) {
  Start(std::make_shared<EventOutbox>(nullptr));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto stream = stub_->RunEpisode(&context);
  for (int frame = 1; frame <= 3; ++frame) {
    glean::v1::EpisodeRequest request;
    request.mutable_step()->set_frame(frame);
    ASSERT_TRUE(stream->Write(request));
    glean::v1::EpisodeResponse response;
    ASSERT_TRUE(stream->Read(&response));
    EXPECT_EQ(response.frame().frame(), frame);
  }
  ASSERT_TRUE(stream->WritesDone());
  glean::v1::EpisodeResponse extra;
  EXPECT_FALSE(stream->Read(&extra));
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_TRUE(service_->events.done.WaitForNotificationWithTimeout(kWait));
}

}  // namespace
}  // namespace glean::rpc

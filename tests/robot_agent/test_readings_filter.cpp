// Whose readings an agent takes (docs/wire.md): the writer filter of robot_agent/node/readings_filter.hpp, fed
// GUIDs by hand, and the run token's text forms (idl/participant.hpp) it relies on. No DDS.
#include "robot_agent/node/readings_filter.hpp"

#include <gtest/gtest.h>

#include "idl/participant.hpp"

namespace swarm::agent {
namespace {

using namespace std::chrono_literals;
using Clock = ReadingsFilter::Clock;

GuidPrefix participant(std::uint8_t id) {
  GuidPrefix p{};
  p.fill(0x01);
  p[11] = id;
  return p;
}

WriterGuid writer(std::uint8_t participant_id, std::uint8_t entity = 3) {
  WriterGuid w{};
  const GuidPrefix p = participant(participant_id);
  for (std::size_t i = 0; i < p.size(); ++i) w[i] = p[i];
  w[15] = entity;
  return w;
}

constexpr std::uint64_t kToken = 0x0123456789abcdefull;

TEST(RunToken, FormatsAsSixteenHexDigitsAndParsesBack) {
  EXPECT_EQ(wire::format_run_token(kToken), "0123456789abcdef");
  EXPECT_EQ(wire::format_run_token(0x2a), "000000000000002a");
  EXPECT_EQ(wire::parse_run_token("0123456789ABCDEF"), kToken);
  EXPECT_EQ(wire::parse_run_token("2a"), 0x2au);
  EXPECT_FALSE(wire::parse_run_token(""));
  EXPECT_FALSE(wire::parse_run_token("0123456789abcdef0"));  // 17 digits
  EXPECT_FALSE(wire::parse_run_token("12g4"));
  EXPECT_FALSE(wire::parse_run_token("-1"));
}

TEST(RunToken, WorldUserDataCarriesItAndOnlyThatFormIsRead) {
  const std::string text = wire::world_user_data(kToken);
  EXPECT_EQ(text, "swarm-world run=0123456789abcdef");
  const auto bytes = [](const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); };
  EXPECT_EQ(wire::run_token_from_user_data(bytes(text)), kToken);
  EXPECT_EQ(wire::run_token_from_user_data(bytes(text + " more=1")), kToken);  // room for more fields
  EXPECT_FALSE(wire::run_token_from_user_data({}));
  EXPECT_FALSE(wire::run_token_from_user_data(bytes("swarm-world run=0123")));  // short
  EXPECT_FALSE(wire::run_token_from_user_data(bytes("swarm-world run=0123456789abcdef0")));
  EXPECT_FALSE(wire::run_token_from_user_data(bytes("swarm-agent run=0123456789abcdef")));
  EXPECT_FALSE(wire::run_token_from_user_data(bytes("swarm-world run=0123456789abcdeg")));
}

TEST(ReadingsFilter, WithATokenTakesOnlyParticipantsThatAnnounceIt) {
  ReadingsFilter filter(kToken, 2s);
  const auto now = Clock::now();
  filter.participant_announced(participant(1), kToken);        // the run's world
  filter.participant_announced(participant(2), std::nullopt);  // a stray
  filter.participant_announced(participant(3), kToken + 1);    // another run's world
  const auto world = filter.judge(writer(1), now);
  EXPECT_EQ(world.drop, ReadingDrop::None);
  EXPECT_TRUE(world.attached);
  EXPECT_FALSE(filter.judge(writer(1), now).attached);  // attached once
  const auto stray = filter.judge(writer(2), now);
  EXPECT_EQ(stray.drop, ReadingDrop::WrongToken);
  EXPECT_TRUE(stray.first_from_writer);
  EXPECT_FALSE(filter.judge(writer(2), now).first_from_writer);  // logged once per writer
  EXPECT_EQ(filter.judge(writer(3), now).drop, ReadingDrop::WrongToken);
  EXPECT_EQ(filter.judge(writer(4), now).drop, ReadingDrop::WrongToken);  // never announced at all
  const auto counts = filter.counts();
  EXPECT_EQ(counts.taken, 2u);
  EXPECT_EQ(counts.wrong_token, 4u);
  EXPECT_EQ(counts.not_attached, 0u);
  EXPECT_EQ(counts.ignored(), 4u);
}

TEST(ReadingsFilter, ATokenHolderThatChangesItsUserDataOrLeavesLosesIt) {
  ReadingsFilter filter(kToken, 2s);
  const auto now = Clock::now();
  filter.participant_announced(participant(1), kToken);
  filter.participant_announced(participant(1), kToken);  // announced again: still one entry
  EXPECT_EQ(filter.judge(writer(1), now).drop, ReadingDrop::None);
  filter.participant_announced(participant(1), std::nullopt);
  EXPECT_EQ(filter.judge(writer(1), now).drop, ReadingDrop::WrongToken);
  filter.participant_announced(participant(1), kToken);
  EXPECT_EQ(filter.judge(writer(1), now).drop, ReadingDrop::None);
  filter.participant_left(participant(1));
  EXPECT_EQ(filter.judge(writer(1), now).drop, ReadingDrop::WrongToken);
}

TEST(ReadingsFilter, WithoutATokenAttachesToTheFirstWriterAndIgnoresTheOthers) {
  ReadingsFilter filter(std::nullopt, 2s);
  const auto t0 = Clock::now();
  EXPECT_TRUE(filter.judge(writer(1), t0).attached);
  const auto other = filter.judge(writer(2), t0 + 1s);
  EXPECT_EQ(other.drop, ReadingDrop::NotAttached);
  EXPECT_TRUE(other.first_from_writer);
  // A second writer of the attached writer's own participant is another writer.
  EXPECT_EQ(filter.judge(writer(1, 7), t0 + 1s).drop, ReadingDrop::NotAttached);
  EXPECT_EQ(filter.judge(writer(1), t0 + 1500ms).drop, ReadingDrop::None);
  // Silence is counted from the attached writer's last taken reading: 1.5 s + 2 s.
  EXPECT_EQ(filter.judge(writer(2), t0 + 3500ms).drop, ReadingDrop::NotAttached);
  EXPECT_EQ(filter.counts().not_attached, 3u);
}

TEST(ReadingsFilter, AttachesToTheNextWriterOnceTheAttachedOneIsSilentForTheTimeout) {
  ReadingsFilter filter(std::nullopt, 2s);
  const auto t0 = Clock::now();
  EXPECT_TRUE(filter.judge(writer(1), t0).attached);
  // The world was killed: its writer is still matched (its participant's lease has not run out), but silent.
  const auto next = filter.judge(writer(2), t0 + 2001ms);
  EXPECT_EQ(next.drop, ReadingDrop::None);
  EXPECT_TRUE(next.attached);
  // Once replaced, the old writer is the foreign one, should it speak again.
  EXPECT_EQ(filter.judge(writer(1), t0 + 2002ms).drop, ReadingDrop::NotAttached);
}

TEST(ReadingsFilter, AttachesToTheNextWriterOnceTheAttachedOneLeaves) {
  ReadingsFilter filter(std::nullopt, 2s);
  const auto t0 = Clock::now();
  filter.judge(writer(1), t0);
  filter.writer_left(writer(2));  // not the attached one: nothing changes
  EXPECT_EQ(filter.judge(writer(2), t0).drop, ReadingDrop::NotAttached);
  filter.writer_left(writer(1));
  EXPECT_TRUE(filter.judge(writer(2), t0).attached);
  filter.participant_left(participant(2));  // a participant that leaves takes its writers with it
  EXPECT_TRUE(filter.judge(writer(3), t0).attached);
}

TEST(ReadingsFilter, WithATokenAttachesToOneOfTheWorldsAnnouncingIt) {
  // Two worlds with the run's token: the first heard drives the agent, the other only once the first is gone.
  ReadingsFilter filter(kToken, 2s);
  const auto t0 = Clock::now();
  filter.participant_announced(participant(1), kToken);
  filter.participant_announced(participant(2), kToken);
  EXPECT_EQ(filter.judge(writer(1), t0).drop, ReadingDrop::None);
  EXPECT_EQ(filter.judge(writer(2), t0).drop, ReadingDrop::NotAttached);
  filter.participant_left(participant(1));
  EXPECT_TRUE(filter.judge(writer(2), t0).attached);
}

TEST(ReadingsFilter, PrintsAGuidAsPrefixAndEntity) {
  EXPECT_EQ(to_string(writer(0xab, 0x03)), "01.01.01.01.01.01.01.01.01.01.01.ab|00.00.00.03");
}

}  // namespace
}  // namespace swarm::agent

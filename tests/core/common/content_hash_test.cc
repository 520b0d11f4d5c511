// Sha256Hex against the FIPS 180-2 / NIST example vectors (an independent oracle).
#include "core/common/content_hash.h"

#include <string>
#include <utility>

#include "gtest/gtest.h"

namespace graspd {
namespace {

TEST(Sha256HexTest, EmptyString) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256HexTest, Abc) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256HexTest, TwoBlockMessage) {
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256HexTest, OneMillionA) {
  EXPECT_EQ(Sha256Hex(std::string(1'000'000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256HexTest, HashesEmbeddedNulBytes) {
  const std::string with_nul("abc\0def", 7);
  EXPECT_NE(Sha256Hex(with_nul), Sha256Hex("abc"));
  EXPECT_EQ(Sha256Hex(with_nul).size(), 64u);
}

// Sha256Hasher: the same digest however the bytes are split (an upload's chunks).
TEST(Sha256HasherTest, PiecesGiveTheDigestOfTheWhole) {
  const std::string bytes = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  for (size_t piece : {size_t{1}, size_t{3}, size_t{55}, size_t{56}, size_t{64}, bytes.size()}) {
    Sha256Hasher hasher;
    for (size_t offset = 0; offset < bytes.size(); offset += piece) {
      hasher.Update(absl::string_view(bytes).substr(offset, piece));
    }
    EXPECT_EQ(std::move(hasher).HexDigest(),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1")
        << "pieces of " << piece;
  }
}

TEST(Sha256HasherTest, NothingAndEmptyPiecesHashAsTheEmptyString) {
  EXPECT_EQ(Sha256Hasher().HexDigest(), Sha256Hex(""));
  Sha256Hasher hasher;
  hasher.Update("");
  hasher.Update("abc");
  hasher.Update("");
  EXPECT_EQ(std::move(hasher).HexDigest(), Sha256Hex("abc"));
}

TEST(Sha256HasherTest, OneMillionAInUploadSizedChunks) {
  const std::string bytes(1'000'000, 'a');
  Sha256Hasher hasher;
  for (size_t offset = 0; offset < bytes.size(); offset += 64 << 10) {
    hasher.Update(absl::string_view(bytes).substr(offset, 64 << 10));
  }
  EXPECT_EQ(std::move(hasher).HexDigest(),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace graspd

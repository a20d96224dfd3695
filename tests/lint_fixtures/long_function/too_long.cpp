// A fixture for tools/check_function_length.py, not compiled (tests/CMakeLists.txt, lint.function_length_*).
// One function here is longer than 120 lines: tooLong, 121 lines from its name to its closing brace.
// justRight is exactly 120 lines (the limit passes). Not to be reported either: the class with inline
// methods (its body is longer than 120 lines), the lambdas and blocks inside justRight, the brace-
// initialised tables, the raw string and character literals with braces, and the #if branches.
// Its line numbers and counts are what the tests check, so clang-format leaves it alone.
// clang-format off
#include <array>
#include <functional>
#include <string>
#include <vector>

namespace fixture {
namespace {

// A brace-initialised table longer than any function.
constexpr std::array<int, 130> kTable = {
    0,
    7,
    14,
    21,
    28,
    35,
    42,
    49,
    56,
    63,
    70,
    77,
    84,
    91,
    98,
    105,
    112,
    119,
    126,
    2,
    9,
    16,
    23,
    30,
    37,
    44,
    51,
    58,
    65,
    72,
    79,
    86,
    93,
    100,
    107,
    114,
    121,
    128,
    4,
    11,
    18,
    25,
    32,
    39,
    46,
    53,
    60,
    67,
    74,
    81,
    88,
    95,
    102,
    109,
    116,
    123,
    130,
    6,
    13,
    20,
    27,
    34,
    41,
    48,
    55,
    62,
    69,
    76,
    83,
    90,
    97,
    104,
    111,
    118,
    125,
    1,
    8,
    15,
    22,
    29,
    36,
    43,
    50,
    57,
    64,
    71,
    78,
    85,
    92,
    99,
    106,
    113,
    120,
    127,
    3,
    10,
    17,
    24,
    31,
    38,
    45,
    52,
    59,
    66,
    73,
    80,
    87,
    94,
    101,
    108,
    115,
    122,
    129,
    5,
    12,
    19,
    26,
    33,
    40,
    47,
    54,
    61,
    68,
    75,
    82,
    89,
    96,
    103,
    110,
    117,
};

struct Point {
    int x{0};
    int y{0};
    bool operator<(const Point& o) const { return x < o.x || (x == o.x && y < o.y); }
};

// A class template whose body is longer than 120 lines, with inline methods and a brace-initialised member.
template <class T>
class Accumulator {
public:
    explicit Accumulator(T start) : total_{start}, weights_{1, 2, 3}, count_(0) {}
    void add(const T& v) {
        total_ += v * weights_[count_ % 3];
        ++count_;
    }
    T operator()() const { return total_; }
    int count() const noexcept { return count_; }

private:
    T total_;
    std::array<int, 3> weights_;
    int count_;
    static constexpr int kSteps[] = {
        0,
        1,
        2,
        3,
        4,
        5,
        6,
        7,
        8,
        9,
        10,
        11,
        12,
        13,
        14,
        15,
        16,
        17,
        18,
        19,
        20,
        21,
        22,
        23,
        24,
        25,
        26,
        27,
        28,
        29,
        30,
        31,
        32,
        33,
        34,
        35,
        36,
        37,
        38,
        39,
        40,
        41,
        42,
        43,
        44,
        45,
        46,
        47,
        48,
        49,
        50,
        51,
        52,
        53,
        54,
        55,
        56,
        57,
        58,
        59,
        60,
        61,
        62,
        63,
        64,
        65,
        66,
        67,
        68,
        69,
        70,
        71,
        72,
        73,
        74,
        75,
        76,
        77,
        78,
        79,
        80,
        81,
        82,
        83,
        84,
        85,
        86,
        87,
        88,
        89,
        90,
        91,
        92,
        93,
        94,
        95,
        96,
        97,
        98,
        99,
        100,
        101,
        102,
        103,
        104,
        105,
        106,
        107,
        108,
        109,
        110,
        111,
        112,
        113,
        114,
        115,
        116,
        117,
        118,
        119,
    };
};

#if defined(FIXTURE_OLD_SIGNATURE)
int configured(int a, int b) {
#else
int configured(int a) {
#endif
    return a + 1;
}

const char* const kScript = R"(int notAFunction() {
    { {{ "quoted" )";
constexpr char kOpen = '{';
constexpr long kMillion = 1'000'000;

}  // namespace

int justRight(int n) {
    // 120 lines from the signature to the closing brace, both included: at the limit.
    const auto scaled = [n](int k) {
        if (k < 0) {
            return 0;
        }
        return k * n;
    };
    const std::vector<int> steps{1, 2, 3};
    int total = configured(n) + kOpen + static_cast<int>(kMillion % 7);
    total += static_cast<int>(std::string(kScript).size());
    for (int s : steps) {
        total += scaled(s);
    }
    total += 2;
    total += 3;
    total += 4;
    total += 5;
    total += 6;
    total += 7;
    total += 8;
    total += 9;
    total += 10;
    total += 11;
    total += 12;
    total += 13;
    total += 14;
    total += 15;
    total += 16;
    total += 17;
    total += 18;
    total += 19;
    total += 20;
    total += 21;
    total += 22;
    total += 23;
    total += 24;
    total += 25;
    total += 26;
    total += 27;
    total += 28;
    total += 29;
    total += 30;
    total += 31;
    total += 32;
    total += 33;
    total += 34;
    total += 35;
    total += 36;
    total += 37;
    total += 38;
    total += 39;
    total += 40;
    total += 41;
    total += 42;
    total += 43;
    total += 44;
    total += 45;
    total += 46;
    total += 47;
    total += 48;
    total += 49;
    total += 50;
    total += 51;
    total += 52;
    total += 53;
    total += 54;
    total += 55;
    total += 56;
    total += 57;
    total += 58;
    total += 59;
    total += 60;
    total += 61;
    total += 62;
    total += 63;
    total += 64;
    total += 65;
    total += 66;
    total += 67;
    total += 68;
    total += 69;
    total += 70;
    total += 71;
    total += 72;
    total += 73;
    total += 74;
    total += 75;
    total += 76;
    total += 77;
    total += 78;
    total += 79;
    total += 80;
    total += 81;
    total += 82;
    total += 83;
    total += 84;
    total += 85;
    total += 86;
    total += 87;
    total += 88;
    total += 89;
    total += 90;
    total += 91;
    total += 92;
    total += 93;
    total += 94;
    total += 95;
    total += 96;
    total += 97;
    total += 98;
    total += 99;
    total += 100;
    total += 101;
    total += 102;
    total += 103;
    total += 104;
    total += 105;
    return total + kTable[static_cast<std::size_t>(n) % kTable.size()];
}

int tooLong(int n,
            int extra) {
    // 121 lines from the signature's first line to the closing brace, both included: one over the limit.
    Accumulator<int> acc(n);
    acc.add(1);
    acc.add(2);
    acc.add(3);
    acc.add(4);
    acc.add(5);
    acc.add(6);
    acc.add(7);
    acc.add(8);
    acc.add(9);
    acc.add(10);
    acc.add(11);
    acc.add(12);
    acc.add(13);
    acc.add(14);
    acc.add(15);
    acc.add(16);
    acc.add(17);
    acc.add(18);
    acc.add(19);
    acc.add(20);
    acc.add(21);
    acc.add(22);
    acc.add(23);
    acc.add(24);
    acc.add(25);
    acc.add(26);
    acc.add(27);
    acc.add(28);
    acc.add(29);
    acc.add(30);
    acc.add(31);
    acc.add(32);
    acc.add(33);
    acc.add(34);
    acc.add(35);
    acc.add(36);
    acc.add(37);
    acc.add(38);
    acc.add(39);
    acc.add(40);
    acc.add(41);
    acc.add(42);
    acc.add(43);
    acc.add(44);
    acc.add(45);
    acc.add(46);
    acc.add(47);
    acc.add(48);
    acc.add(49);
    acc.add(50);
    acc.add(51);
    acc.add(52);
    acc.add(53);
    acc.add(54);
    acc.add(55);
    acc.add(56);
    acc.add(57);
    acc.add(58);
    acc.add(59);
    acc.add(60);
    acc.add(61);
    acc.add(62);
    acc.add(63);
    acc.add(64);
    acc.add(65);
    acc.add(66);
    acc.add(67);
    acc.add(68);
    acc.add(69);
    acc.add(70);
    acc.add(71);
    acc.add(72);
    acc.add(73);
    acc.add(74);
    acc.add(75);
    acc.add(76);
    acc.add(77);
    acc.add(78);
    acc.add(79);
    acc.add(80);
    acc.add(81);
    acc.add(82);
    acc.add(83);
    acc.add(84);
    acc.add(85);
    acc.add(86);
    acc.add(87);
    acc.add(88);
    acc.add(89);
    acc.add(90);
    acc.add(91);
    acc.add(92);
    acc.add(93);
    acc.add(94);
    acc.add(95);
    acc.add(96);
    acc.add(97);
    acc.add(98);
    acc.add(99);
    acc.add(100);
    acc.add(101);
    acc.add(102);
    acc.add(103);
    acc.add(104);
    acc.add(105);
    acc.add(106);
    acc.add(107);
    acc.add(108);
    acc.add(109);
    acc.add(110);
    acc.add(111);
    acc.add(112);
    acc.add(113);
    acc.add(114);
    acc.add(115);
    return acc() + acc.count() + extra;
}

}  // namespace fixture

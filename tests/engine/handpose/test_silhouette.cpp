// Silhouette cleaning, moment normalisation and the damage model, against shapes whose answer is
// known: a disc with a hole and a speck, ellipses turned and scaled.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "handpose/feature_set.h"
#include "handpose/silhouette.h"

namespace grasp::handpose {
namespace {

// An ellipse with a thumb-like bump on one end, so that the shape has a front and a back.
cv::Mat handLike(double angle_deg, double scale, cv::Point2d centre = {32, 32}) {
    cv::Mat img = cv::Mat::zeros(64, 64, CV_8UC1);
    const double a = angle_deg * M_PI / 180.0;
    cv::ellipse(img, cv::Point(static_cast<int>(std::lround(centre.x)), static_cast<int>(std::lround(centre.y))),
                cv::Size(static_cast<int>(std::lround(7 * scale)), static_cast<int>(std::lround(16 * scale))),
                angle_deg, 0, 360, 255, cv::FILLED);
    // The bump: 12 px (scaled) along the ellipse's long axis (its +y before turning) and 6 px aside.
    const cv::Point2d along(-std::sin(a), std::cos(a)), aside(std::cos(a), std::sin(a));
    const cv::Point2d bump = centre + scale * (12.0 * along + 6.0 * aside);
    cv::circle(img, cv::Point(static_cast<int>(std::lround(bump.x)), static_cast<int>(std::lround(bump.y))),
               static_cast<int>(std::lround(5 * scale)), 255, cv::FILLED);
    return img;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
    const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
    return either > 0 ? both / either : 1.0;
}

TEST(Silhouette, CleaningKeepsTheLargestComponentWithItsHolesFilled) {
    cv::Mat img = cv::Mat::zeros(64, 64, CV_8UC1);
    cv::circle(img, {30, 30}, 15, 255, cv::FILLED);
    const cv::Mat disc = img.clone();
    cv::circle(img, {28, 32}, 3, 0, cv::FILLED);         // a hole
    img.at<std::uint8_t>(30, 30) = 0;                    // a pinhole
    cv::rectangle(img, cv::Rect(55, 5, 3, 3), 255, -1);  // speckle outside
    img.at<std::uint8_t>(60, 2) = 255;
    const cv::Mat clean = cleanSilhouette(img);
    EXPECT_EQ(cv::countNonZero(clean != disc), 0) << "exactly the disc: holes filled, specks gone";
    EXPECT_EQ(cv::countNonZero(cleanSilhouette(cv::Mat::zeros(64, 64, CV_8UC1))), 0);
    // A notch open to the outside is not a hole.
    cv::Mat notched = disc.clone();
    cv::rectangle(notched, cv::Rect(28, 10, 4, 12), 0, cv::FILLED);
    EXPECT_EQ(cv::countNonZero(cleanSilhouette(notched) != notched), 0);
}

TEST(Silhouette, NormalisingUndoesRotationAndScale) {
    const cv::Mat reference = normaliseSilhouette(handLike(0.0, 1.0));
    for (double angle : {-30.0, -12.0, 17.0, 30.0, 75.0, 160.0})
        for (double scale : {0.85, 1.0, 1.15}) {
            SCOPED_TRACE(testing::Message() << angle << " deg, scale " << scale);
            const cv::Mat n = normaliseSilhouette(handLike(angle, scale, {30.5, 33.5}));
            EXPECT_GT(iou(n, reference), 0.85);
            const cv::Moments m = cv::moments(n, true);
            const double theta = 0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02) * 180.0 / M_PI;
            EXPECT_NEAR(std::abs(theta), 90.0, 2.0) << "the main axis is vertical";
            EXPECT_NEAR(m.m10 / m.m00, 31.5, 1.0);
            EXPECT_NEAR(m.m01 / m.m00, 31.5, 1.0);
        }
    // Unprepared, the same shapes differ far more.
    EXPECT_LT(iou(handLike(30.0, 1.15), handLike(0.0, 1.0)), 0.7);
}

TEST(Silhouette, DamageIsSeededAndBoundedAsItsOptionsSay) {
    const cv::Mat hand = handLike(0.0, 1.0);
    const cv::Mat a = damageSilhouette(hand, 7), b = damageSilhouette(hand, 7), c = damageSilhouette(hand, 8);
    EXPECT_EQ(cv::countNonZero(a != b), 0) << "the same seed, the same damage";
    EXPECT_GT(cv::countNonZero(a != c), 0);
    // Rotation alone: the main axis turns by at most the bound; scale alone: the area by its square.
    const auto axis_deg = [](const cv::Mat& img) {
        const cv::Moments m = cv::moments(img, true);
        return 0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02) * 180.0 / M_PI;
    };
    SilhouetteDamage turn_only{30.0, 0.0, 0, 0.0, 0.0, 0.0};
    double largest_turn = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        double turn = std::fmod(std::abs(axis_deg(damageSilhouette(hand, seed, turn_only)) - axis_deg(hand)), 180.0);
        turn = std::min(turn, 180.0 - turn);  // an axis, not a direction
        EXPECT_LE(turn, 30.5) << seed;
        largest_turn = std::max(largest_turn, turn);
    }
    EXPECT_GT(largest_turn, 15.0) << "twenty draws turn by more than half the bound";
    SilhouetteDamage scale_only{0.0, 0.15, 0, 0.0, 0.0, 0.0};
    const double area = cv::countNonZero(hand);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const double ratio = cv::countNonZero(damageSilhouette(hand, seed, scale_only)) / area;
        EXPECT_GT(ratio, 0.85 * 0.85 * 0.95) << seed;
        EXPECT_LT(ratio, 1.15 * 1.15 * 1.05) << seed;
    }
    // Cleaning takes back the holes and speckle of an unturned, unscaled copy: only edges differ.
    SilhouetteDamage no_motion{0.0, 0.0, 4, 0.0, 0.01, 0.05};
    const cv::Mat speckled = damageSilhouette(hand, 3, no_motion);
    EXPECT_GT(cv::countNonZero(speckled != hand), 10);
    EXPECT_LT(cv::countNonZero(cleanSilhouette(speckled) != hand), 8);
}

TEST(Silhouette, FeatureSetNamesCarryThePreparation) {
    FeatureSet set;
    set.widths = {1, 2, 4, 8};
    set.prep = SilhouettePrep::Normalised;
    EXPECT_EQ(set.name(), "hlac25_r1-2-4-8_valid_norm");
    EXPECT_EQ(parseFeatureSet(set.name()), set);
    EXPECT_EQ(parseFeatureSet("hlac25_r1_pad_clean").prep, SilhouettePrep::Clean);
    EXPECT_EQ(parseFeatureSet("hlac25_r1_valid").prep, SilhouettePrep::None);
    EXPECT_THROW(parseFeatureSet("hlac25_r1_valid_tidy"), InputError);
    // The features of a prepared set are those of the prepared image.
    const cv::Mat hand = handLike(20.0, 1.1);
    FeatureSet plain = set;
    plain.prep = SilhouettePrep::None;
    EXPECT_EQ(set.compute(hand), plain.compute(normaliseSilhouette(hand)));
}

}  // namespace
}  // namespace grasp::handpose

// SPDX-License-Identifier: MIT
// funnel_path() on the channels of planner crowds that once went wrong, checked as the planner
// checks its path.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dynchan/funnel/funnel.hpp"
#include "testkit/funnel_channels.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using testkit::describe;
using testkit::expect_consistent_planner_properties;
using testkit::expect_planner_properties;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Regressions from planner crowds (tests/planner/test_plan_properties.cpp at
// DYNCHAN_TEST_COUNT=3000): the circles and portals plan() passed to the funnel, renumbered to the
// gate ends. Workspace corners and frame corners are radius-0 anchors.

TEST(FunnelPath, PassesExactlyThroughAPinchAtARadiusZeroAnchor) {
  // Seed 1 case 1127: the circle of gate end 4 touches the corner (8.77, 0) after shrinking, so
  // the gate {4, 3} is a pinch at the anchor itself, reached at the end of an arc around circle
  // 4. The arc used to end an ulp beside the corner (the segment to it was too short to emit),
  // and the gates ending at the corner were missed.
  const Vec2 start{0.0, 4.385290096535146};
  const Vec2 goal{8.770580193070291, 4.385290096535146};
  const std::vector<Circle> circles{
      {{1.1928308763031557, 3.8821301096044856}, 1.2946101621377055},
      {{0.0, 0.0}, 0.0},
      {{3.61368107999072, 1.388534508495479}, 1.9266870241045038},
      {{8.770580193070291, 0.0}, 0.0},
      {{8.184975275166325, 0.7058270101832695}, 0.9171286104890439},
      {{7.299968585450053, 3.205110899761747}, 1.2889189548272033},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {4, 3}, {5, 3}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  const Vec2 corner = circles[3].center;
  bool through = false;
  for (const PathPiece& p : path.pieces) through = through || p.to == corner;
  EXPECT_TRUE(through) << describe(path);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
}

TEST(FunnelPath, KeepsARadiusZeroAnchorThatABigCircleOnTheOtherSideReachesPast) {
  // Seed 1 case 2345: the corner (0, 14.68) is the left end of the first three gates; the right
  // ends' circles reach past the workspace edge, so the tangent between two of them runs outside
  // the corner. The funnel used to pop the corner (seen from the start it looked hidden) and then
  // walk the right chain, leaving the corner on the wrong side.
  const Vec2 start{0.0, 7.337993857053428};
  const Vec2 goal{14.675987714106856, 7.337993857053428};
  const std::vector<Circle> circles{
      {{0.0, 14.675987714106856}, 0.0},
      {{0.4134064113265374, 13.169013111407788}, 1.1837046442987933},
      {{1.9148138790190055, 14.012716297047564}, 2.0263202669107474},
      {{10.574355410031048, 14.376682957471418}, 1.7054717900068561},
      {{14.675987714106856, 14.675987714106856}, 0.0},
      {{10.521089981697553, 13.843625869928875}, 1.4337702272772834},
      {{13.503750082587795, 11.829361629481946}, 1.3625538980432927},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {4, 3}, {4, 5}, {4, 6}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
}

TEST(FunnelPath, DropsAnAnchorBehindTheStartThatOnlySeemsToBeWrapped) {
  // Seed 1 case 2113: the start lies on the circle of gate end 2 (its radius was clamped to the
  // start). The corner (0, 0), behind the start, first in the right chain, seemed wrapped by a
  // U-turn because the tangent from it to that circle runs just outside the start; kept, it
  // hid the channel and the path went straight to the goal.
  const Vec2 start{0.0, 13.416407864998739};
  const Vec2 goal{26.832815729997478, 13.416407864998739};
  const std::vector<Circle> circles{
      {{0.7180315179556782, 18.517390916030813}, 1.9145649188491314},
      {{0.0, 0.0}, 0.0},
      {{1.3027898263477362, 13.689735192635299}, 1.3311533193693759},
      {{6.934615924351765, 18.3821659847699}, 1.4483960009862118},
      {{1.0866175102648172, 23.24077769398169}, 1.5835112681635999},
      {{0.0, 26.832815729997478}, 0.0},
      {{12.418335092252063, 21.874786476434558}, 2.060103201745808},
      {{14.743532522618379, 23.39050509976147}, 1.7391314883379598},
      {{22.102219718364314, 26.206191100624174}, 1.686609225921065},
      {{26.832815729997478, 26.832815729997478}, 0.0},
      {{22.294749995395716, 24.71291062528236}, 1.331394490328917},
      {{25.295663096796385, 19.386923991676458}, 1.128342414336852},
      {{25.62554411710945, 10.529591900958907}, 1.8091046219973563},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {5, 4}, {5, 6}, {5, 7}, {5, 8}, {9, 8}, {9, 10}, {9, 11}, {9, 12}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
}

TEST(FunnelPath, WrapsTheCircleAGoalOnItsFarSideLiesOn) {
  // Seed 1 case 2962: the goal lies on the circle of the last gate's left end (its radius was
  // clamped to the goal), on its far side: the path wraps it by more than half a turn. The turn
  // there looked the wrong way and the circle was popped, leaving it on the wrong side.
  const Vec2 start{0.0, 3.3709993123162105};
  const Vec2 goal{6.741998624632421, 3.3709993123162105};
  const std::vector<Circle> circles{
      {{1.4149482178216846, 5.412492429125336}, 1.4160198419800867},
      {{0.0, 0.0}, 0.0},
      {{2.2030486815982573, 3.9006104181318677}, 1.5555039880573576},
      {{6.741998624632421, 0.0}, 0.0},
      {{6.559019513855465, 2.2229396134024957}, 1.1625499676360476},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {4, 3}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
}

TEST(FunnelPath, ReachesACircleThatTheTangentEntersJustAtTheGoal) {
  // Seed 1 case 1479: the goal lies on the circles of gate ends 17 and 19; the tangent from the
  // apex to the goal passes circle 19's centre on the wrong side and meets the circle exactly at
  // the goal. Whether it "reaches" the circle fell to rounding, and the path skipped it.
  const Vec2 start{0.0, 10.801234497346433};
  const Vec2 goal{21.602468994692867, 10.801234497346433};
  const std::vector<Circle> circles{
      {{0.6629730257381478, 20.444648572620626}, 1.5},
      {{0.0, 0.0}, 0.0},
      {{3.6341915487972725, 6.852820717325497}, 1.5},
      {{4.124659690465663, 10.641895678094512}, 1.5},
      {{6.547074870689698, 19.479620427466234}, 1.5},
      {{8.289346194150268, 14.47277777049985}, 1.5},
      {{7.242692332228382, 19.313750953845446}, 1.5},
      {{8.80478038075038, 18.9682960305024}, 1.5},
      {{10.460642521457586, 12.534742574951256}, 1.5},
      {{15.407017492495987, 13.914345933045231}, 1.5},
      {{15.205548725154397, 11.142189809723988}, 1.5},
      {{10.022541659741675, 10.837931226307159}, 1.5},
      {{12.110168487971807, 8.479531534322263}, 1.5},
      {{16.14782803455819, 9.4778140944129}, 1.5},
      {{13.550938229553637, 6.56485553477425}, 1.5},
      {{17.122043732671678, 3.8399983227288166}, 1.5},
      {{19.198071279639723, 8.162400693446466}, 1.5},
      {{20.631951886081367, 10.661107339220049}, 0.9805809903073799},
      {{17.358704739908845, 13.565955641527795}, 1.5},
      {{21.113040366437005, 11.969377218067766}, 1.2665298252037542},
      {{17.013843255306217, 16.238086359924825}, 1.5},
      {{21.095845964602386, 19.759239716255866}, 1.5},
      {{21.602468994692867, 21.602468994692867}, 0.0},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {4, 3}, {4, 5}, {6, 5}, {7, 5}, {7, 8}, {9, 8}, {10, 8}, {10, 11}, {10, 12}, {13, 12}, {13, 14}, {13, 15}, {13, 16}, {13, 17}, {18, 17}, {18, 19}, {20, 19}, {21, 19}, {22, 19}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
}

TEST(FunnelPath, WrapsABigCircleInsteadOfTheSmallerOverlappingOneItWasEnteredBeside) {
  // Default seed case 361: the path wraps circle 8, and circle 7 (same side, bigger, overlapping
  // it, poking out beyond it where the path runs) is entered next to it. Inserted beside 8, the
  // path turned the wrong way at 7 (the tangent on to 8 runs round the far side), 7 was dropped,
  // entered again, and so on until the pass limit, leaving the path 1.2 m inside circle 7. Circle
  // 8 is the one to drop: the path wraps 7.
  const Vec2 start{0.0, 14.832396974191326};
  const Vec2 goal{29.664793948382652, 14.832396974191326};
  const std::vector<Circle> circles{
      {{0.0, 29.664793948382652}, 0.0},
      {{0.6569604191085607, 13.554431425586033}, 1.4327984944040413},
      {{1.644003745217079, 14.799451264620949}, 1.4061909157452717},
      {{5.449874248014552, 24.452678312603645}, 1.865295667809209},
      {{8.800472066999355, 24.303610222915303}, 2.1163339785575075},
      {{21.15903480054984, 27.284055256785994}, 1.8506011562610118},
      {{29.664793948382652, 29.664793948382652}, 0.0},
      {{25.37824279329392, 27.81295467431739}, 1.7827283901343356},
      {{25.0436899179668, 27.231782962894954}, 1.2386690779853629},
      {{26.75170606674494, 21.20485104870586}, 1.3741834393005674},
      {{27.869615926027667, 20.076194910784814}, 1.5952652594212045},
      {{28.366901227928718, 17.322562621623906}, 1.9575136647960414},
      {{28.978232870583323, 10.609249018595996}, 1.3416402851585367},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {6, 5}, {6, 7}, {6, 8}, {6, 9}, {6, 10}, {6, 11}, {6, 12}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
}

// ---------------------------------------------------------------------------------------------
// Regressions from planner crowds at DYNCHAN_TEST_COUNT=3000 and 20000 (issue #2): the circles and
// portals plan() passed to the funnel, renumbered to the gate ends, before make_circles_consistent()
// had its last say; the test runs it as plan() does, then the funnel, and checks the path against
// the circles it returned. The scenes are also saved by the planner property test's regression
// list (tests/planner/test_plan_properties.cpp).

TEST(FunnelPath, KeepsALeftAndARightCircleThatOverlappedWithoutBeingTheEndsOfOneGate) {
  // Seed 1 case 2255: circle 5 (left) and circle 1 (right) overlapped by 0.06 m, but no portal
  // has both, so make_circles_consistent() left them; no path can keep both, and the path cut
  // circle 1 by 0.04 m. They now shrink to touching, and the path passes where they touch.
  const Vec2 start{0.0, 5.883484054145521};
  const Vec2 goal{11.766968108291042, 5.883484054145521};
  std::vector<Circle> circles{
      {{0.0, 11.766968108291042}, 0.0},
      {{0.24487397288787835, 4.038789261643124}, 0.1966393036446739},
      {{0.34339252625577493, 5.254816650466542}, 0.3792178836798554},
      {{0.7280225602742887, 3.746914849736217}, 0.36782790516331915},
      {{0.0, 0.0}, 0.0},
      {{1.6652662767466713, 3.7856281133854566}, 1.3058708150823375},
      {{8.563579288751306, 1.773182970038635}, 1.8228933793971258},
      {{10.672249468721791, 0.502182027441865}, 1.204406778669887},
      {{11.766968108291042, 0.0}, 0.0},
      {{10.507251095260909, 3.5296515517773157}, 1.3123630768627697},
      {{11.530881232593336, 6.725285888605718}, 0.8742810425585457},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {3, 1}, {3, 4}, {5, 4}, {6, 4}, {7, 4}, {7, 8}, {9, 8}, {10, 8}};
  const std::vector<Circle> fixed = expect_consistent_planner_properties(start, goal, circles, portals);
  EXPECT_LE(fixed[5].radius + fixed[1].radius, distance(fixed[5].center, fixed[1].center) * (1 + 1e-12));
}

TEST(FunnelPath, KeepsALeftAndARightCircleThatOverlappedByMicrometres) {
  // Seed 3 case 2801: circle 4 (left) and circle 2 (right) overlapped by 3.2e-6 m; the path
  // entered circle 2 by as much.
  const Vec2 start{0.0, 2.7735009811261455};
  const Vec2 goal{5.547001962252291, 2.7735009811261455};
  std::vector<Circle> circles{
      {{0.0, 5.547001962252291}, 0.0},
      {{3.9803002334646322, 4.368007916204527}, 1.7948036277643633},
      {{4.801026699787302, 5.119683122543592}, 0.8597010642697508},
      {{5.250618201718191, 5.378538247883706}, 0.34091546836011266},
      {{5.547001962252291, 5.547001962252291}, 0.0},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {4, 3}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, WrapsANearlyConcentricBiggerCircleByMoreThanHalfATurn) {
  // Default seed case 1046: the goal lies on circles 5 and 6 (right, nearly concentric: 5 pokes
  // out of 6 by 4 mm, beyond the goal). The funnel wraps 5 by 3.09 rad; 6, entered by that arc,
  // is inserted before it and takes the turn over: 3.22 rad, more than half a turn, so that its
  // raw turn looks the wrong way. It was taken for a wrong-way turn and dropped, again and again,
  // and the path ran straight to the goal on the wrong side of both circles.
  const Vec2 start{0.0, 5.669467095138408};
  const Vec2 goal{11.338934190276817, 5.669467095138408};
  std::vector<Circle> circles{
      {{0.6786196464279035, 7.381768686517939}, 1.6510177298085362},
      {{0.0, 0.0}, 0.0},
      {{5.922593784569601, 6.827218239415013}, 1.3936289876237697},
      {{7.074149833712945, 0.9257981658701477}, 1.7897518787519866},
      {{6.621981783119027, 6.4634200350915965}, 1.304107983798129},
      {{10.382831733593678, 6.533985961634855}, 1.2890014655553477},
      {{10.297685788935699, 6.6568734622667645}, 1.4349806852850153},
      {{7.8401342760962285, 8.100068530227995}, 1.2650282335722725},
      {{11.338934190276817, 11.338934190276817}, 0.0},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {4, 3}, {4, 5}, {4, 6}, {7, 6}, {8, 6}, {8, 5}};
  const std::vector<Circle> fixed = expect_consistent_planner_properties(start, goal, circles, portals);
  const FunnelPath path = funnel_path(start, goal, fixed, portals);
  bool wraps_six = false;
  for (const PathPiece& p : path.pieces) {
    wraps_six |= p.kind == PathPiece::Kind::arc && p.circle == 6 && std::abs(p.sweep_rad) > kPi;
  }
  EXPECT_TRUE(wraps_six) << describe(path);
}

TEST(FunnelPath, CrossesTheGatesInOrderWhereAnEndCircleReachedAGateTheChannelComesBackTo) {
  // Seed 42 case 1825: the channel leaves the corner (0, 0) after gate (2, 1), winds round vertex
  // 3 and comes back to the corner with gate (6, 1). Circle 2 reached across that gate (1.13 m
  // from its centre, radius 1.48), closing off the corner between gate (2, 1), circle 2 and gate
  // (6, 1): every path through the gap of (2, 1) had to cross (6, 1) right there, before the
  // gates round vertex 3. Circle 2 now keeps off that gap.
  const Vec2 start{0.0, 18.439088914585774};
  const Vec2 goal{36.87817782917155, 18.439088914585774};
  std::vector<Circle> circles{
      {{1.905168551070119, 12.33839376745537}, 1.2657656150530365},
      {{0.0, 0.0}, 0.0},
      {{1.6354303322908381, 1.3344697060157094}, 1.4841323624746712},
      {{8.430282337425103, 1.3914882305485166}, 0.9902414090589777},
      {{5.909412397269992, 4.812369765623677}, 1.3678820370184763},
      {{9.013721069410577, 2.992156572432182}, 0.7134428030793578},
      {{11.490915171167089, 1.4001681795972778}, 1.6476278468611438},
      {{36.87817782917155, 0.0}, 0.0},
      {{33.82172765750266, 0.7547539904122174}, 1.2745687691387433},
      {{35.880721491705636, 9.28999326818291}, 1.4423309562070328},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {4, 3}, {5, 3}, {6, 3}, {6, 1}, {6, 7}, {8, 7}, {9, 7}};
  const std::vector<Circle> fixed = expect_consistent_planner_properties(start, goal, circles, portals);
  EXPECT_LT(fixed[2].radius, distance_to_segment(fixed[2].center, fixed[6].center, fixed[1].center));
}

TEST(FunnelPath, DropsTheBigCircleWhenTheSmallerOneJustInsertedTakesOverItsTurn) {
  // Default seed case 3539: the path wraps circle 3 and enters circle 2 (same side, smaller,
  // poking out of 3 where the path runs). Inserted beside 3, circle 2 takes 3's turn over and 3
  // turns the wrong way; the rule for a big circle turning the wrong way beside a smaller one
  // (see WrapsABigCircleInsteadOfTheSmallerOverlappingOneItWasEnteredBeside) dropped 2 instead,
  // which was entered, and inserted, once more, until the pass limit: the path cut circle 2 by
  // 0.74 m.
  const Vec2 start{0.0, 6.504436355879909};
  const Vec2 goal{13.008872711759818, 6.504436355879909};
  std::vector<Circle> circles{
      {{0.0, 13.008872711759818}, 0.0},
      {{1.4298955987554494, 3.3479881654393724}, 1.8122483480433356},
      {{0.6638376279669219, 11.852240145906638}, 1.3131781537466414},
      {{1.7523394635252756, 10.916884038022607}, 2.01109035092294},
      {{8.090488841983857, 11.831424917204272}, 2.263183678838728},
      {{13.008872711759818, 13.008872711759818}, 0.0},
      {{11.59396995020738, 8.209730070865122}, 1.2539051552892029},
      {{12.61889465423219, 3.5606408214895233}, 1.5860255213892172},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {5, 4}, {5, 6}, {5, 7}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, DoesNotTakeACircleJustBehindTheStartForOnePassedOnTheWrongSide) {
  // Default seed case 14255: the start lies 0.16 m above circle 1, the right end of the first
  // gate; the channel runs north, west of circle 2, then east along the workspace's top edge.
  // The tangent from the start to circle 2 heads north-west, away from circle 1, but its line
  // crosses circle 1's disk behind the start, and the funnel took circle 1 for one that the path
  // passes on the wrong side: it kept it, and the path ran straight to the goal, south of all
  // the circles, missing the gates along the top.
  const Vec2 start{0.0, 5.883484054145521};
  const Vec2 goal{11.766968108291042, 5.883484054145521};
  std::vector<Circle> circles{
      {{0.0, 11.766968108291042}, 0.0},
      {{0.2374208386274701, 3.538138169164211}, 2.18132781906111},
      {{0.302612217864149, 8.325747253178207}, 1.9237233818322093},
      {{2.016161701590697, 9.793754416345871}, 1.4932294748867456},
      {{4.603159244690616, 10.171677680001038}, 1.3587203224380706},
      {{9.240690423146047, 11.467258002755946}, 1.5412535422659313},
      {{11.766968108291042, 11.766968108291042}, 0.0},
      {{9.217099049652274, 8.424878700638406}, 1.5137298242623087},
      {{11.360914847875971, 3.8320633266258444}, 1.299852050751157},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {6, 5}, {6, 7}, {6, 8}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, UndoesTheLoopsOfTheFunnelAroundNestedSameSideCircles) {
  // Random channel seed 20208465 (FunnelPath.KeepsEveryPropertyOnRandomChannels with
  // DYNCHAN_TEST_COUNT=20000): oversized left circles nest (the anchor 13 lies 0.016 m inside
  // circle 10, circle 12 inside circle 10 too), the funnel decides on tangents between them that
  // do not exist (clamped), and its path loops back round circle 21 and wraps circle 10 by 4 rad.
  // The tightener must undo the loops; a first version of the wrap estimates for inserted circles
  // (see WrapsANearlyConcentricBiggerCircleByMoreThanHalfATurn) kept them.
  const Vec2 start{-1.5679613029535928, -0.24336607693203027};
  const Vec2 goal{-6.034599460792184, 1.1702813246405304};
  std::vector<Circle> circles{
      {{-1.1728714152781166, -1.06296781018411}, 0.472896405508904},
      {{-1.665562144287294, -1.3143134428410725}, 0.0},
      {{-2.364592137819247, -1.412264537476636}, 0.5618873217718641},
      {{-3.0537354926545417, -1.2595596414060006}, 0.42620150335509865},
      {{-3.6459550709664037, -0.875485013421141}, 0.5382874240626313},
      {{-4.066454973324645, -0.30854834948565557}, 0.5309821072493857},
      {{-4.203178993575733, 0.13318187028371226}, 0.7397027722176729},
      {{-4.306498430449234, 0.32602874765279655}, 0.5209224619818933},
      {{-4.447908117927222, 0.4929662342585379}, 0.47516271235047314},
      {{-4.621138430791385, 0.6265928889792485}, 0.4309649833715582},
      {{-4.818508925378501, 0.7209841598325496}, 0.45362884172705265},
      {{-4.9905988862782005, 0.7676319904506348}, 0.2753286040832584},
      {{-5.12791764906312, 0.7578843012974151}, 0.13766430204162985},
      {{-5.255920699821212, 0.7072218985392524}, 0.0},
      {{-5.458125501840396, 0.5297816857005377}, 0.2690200942157771},
      {{-1.9928081947207117, 0.4504867238776681}, 0.3415903795131643},
      {{-2.203522053544952, 0.32075233106110934}, 0.09414070184094939},
      {{-2.296751928635645, 0.30768855925965977}, 0.0},
      {{-2.388663219260313, 0.3280548647374401}, 0.09414070184094935},
      {{-2.467647751859992, 0.37927903240385363}, 0.18828140368189888},
      {{-2.5237299711284775, 0.4548915738571597}, 0.28242210552284774},
      {{-2.6087749146986177, 0.7818085596936268}, 0.5861841363647036},
      {{-2.883257069795267, 1.2941325531812593}, 0.5608347142677177},
      {{-3.2589311631221967, 1.737624721514146}, 0.0},
      {{-3.719141081428647, 2.0926221283525437}, 0.5812196897642202},
      {{-4.243482680126012, 2.3433853944923584}, 0.5106924418223923},
      {{-4.849378411838601, 2.4831195965130926}, 0.5435046860665083},
      {{-5.510051638253003, 2.436221145694473}, 0.5177521962939347},
      {{-6.125904758541399, 2.1924722769359724}, 0.0},
      {{-6.544307999605561, 1.8650900884687813}, 0.5312629946256022},
  };
  const std::vector<Portal> portals{{0, 15}, {0, 16}, {1, 16}, {1, 17}, {2, 17}, {3, 17}, {3, 18}, {4, 18}, {4, 19}, {5, 19}, {5, 20}, {6, 20}, {6, 21}, {6, 22}, {7, 22}, {8, 22}, {8, 23}, {8, 24}, {9, 24}, {9, 25}, {10, 25}, {11, 25}, {11, 26}, {12, 26}, {12, 27}, {12, 28}, {13, 28}, {13, 29}, {14, 29}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, SamplesATightUTurnRoundASmallCircleOnItsSide) {
  // Seed 42 case 5687 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: the channel fans
  // round left circle 0 (radius 0.065 m) through gates to 1, 2 and 3; the path wraps it by 3.25 rad
  // in an arc 0.21 m long, shorter than the planner's sample step. Sampled as one chord, the arc
  // passed the circle's centre on its wrong side, and the sampled path missed the gates to 1 and 2.
  const Vec2 start{0.0, 4.3852900965351456};
  const Vec2 goal{8.7705801930702911, 4.3852900965351456};
  std::vector<Circle> circles{
      {{2.379866410117796, 4.1133469852081195}, 0.065385102689432248},
      {{0.0, 0.0}, 0.0},
      {{2.8790218886553212, 3.8257491394880527}, 0.23666359644732929},
      {{2.3962403438664959, 4.5535350958773106}, 0.37510743808840985},
      {{0.0, 8.7705801930702911}, 0.0},
      {{5.4024632651427362, 8.0423744988251418}, 2.0320951768127564},
      {{8.7705801930702911, 8.7705801930702911}, 0.0},
      {{7.3300856803654373, 7.9856613760036046}, 1.5337792302039746},
      {{6.7994484731358948, 5.7388467652372377}, 1.5220369959865312},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {4, 3}, {4, 5}, {6, 5}, {6, 7}, {6, 8}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, AdvancesPastAChainCircleNearlyInsideTheApexCircle) {
  // Seed 42 case 13109 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: apex circle 3 nearly
  // contains right circle 4, the first of the right chain 4, 5, 8, ..., 13 along the top and east
  // walls. The goal's tangent from 3 turned past the short tangent to 4 without reaching 4, and
  // the funnel took the goal straight from 3, across the right chain: the path missed every gate
  // from the one to 7 on.
  const Vec2 start{0.0, 11.766968108291042};
  const Vec2 goal{23.533936216582084, 11.766968108291042};
  std::vector<Circle> circles{
      {{0.0, 23.533936216582084}, 0.0},
      {{1.038720487873193, 6.839808468784784}, 1.2238358007079009},
      {{3.1322391018008933, 17.35172147699814}, 1.2924260685731939},
      {{2.717595057204107, 20.821587550582727}, 1.9994722050158591},
      {{2.4693767055433522, 21.636887831123879}, 1.1751288513542195},
      {{8.0758423739480296, 22.086234895770108}, 2.0120255148077444},
      {{23.533936216582084, 23.533936216582084}, 0.0},
      {{14.867010991065468, 21.952613771752397}, 1.2334695613507116},
      {{19.286863191846411, 22.33971378127583}, 1.7419252295546959},
      {{20.685206461693987, 21.928085419163573}, 1.4387023144365432},
      {{20.458325706707697, 20.839425487657984}, 1.2194986356858275},
      {{22.60113092813944, 16.648530887108475}, 1.261383773804267},
      {{22.900590477267556, 10.312098319055341}, 1.5867491702025873},
      {{23.005829265397299, 8.197405756826214}, 1.3316743547763474},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {6, 5}, {6, 7}, {6, 8}, {6, 9}, {6, 10}, {6, 11}, {6, 12}, {6, 13}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, IgnoresACircleOfTheOtherSidePassedLongBeforeWhenAShortTangentTurnsBack) {
  // Seed 99 case 2192 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=3000: the right chain
  // 8, 11, 12 turns south at 12 towards 13; the line of the tangent 12 -> 13 has left circle 6,
  // which the path passed (on its left) 13 m back, "abreast" on its wrong side. The funnel took
  // that for the tangent swinging past 6, committed 8, 11, 12 and then 6, and the path went round
  // 11 by 3.3 rad, back west round 6 and east again, entering circle 12.
  const Vec2 start{0.0, 11.180339887498947};
  const Vec2 goal{22.360679774997894, 11.180339887498947};
  std::vector<Circle> circles{
      {{-8.0, -6.3841686173913894}, 0.0},
      {{1.1988166563359559, 15.414168146597005}, 1.6559120863444909},
      {{-8.0, 29.551191206296036}, 0.0},
      {{0.82035283415459626, 19.977179874499598}, 1.3628654026971256},
      {{2.345893310474668, 21.353219137388539}, 1.3776348487969936},
      {{4.3700372674431369, 14.052314635799075}, 1.32067227917372},
      {{8.0359815266986878, 21.551191206296036}, 1.8043969077504605},
      {{12.205882323553189, 13.745947962009639}, 1.3327121171258156},
      {{13.777895103370586, 20.049143884561609}, 1.4834004626976716},
      {{16.941721196554067, 20.172335974816246}, 1.7782066590909542},
      {{30.360679774997894, 29.551191206296036}, 0.0},
      {{19.092190674164723, 20.511120951848099}, 1.9762267737892967},
      {{19.826762131629987, 19.638166186499696}, 1.6314991149097195},
      {{19.121414639165064, 15.339754106285428}, 1.3249557361966806},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {3, 1}, {4, 1}, {4, 5}, {6, 5}, {6, 7}, {6, 8}, {6, 9}, {10, 9}, {10, 11}, {10, 12}, {10, 13}};
  make_circles_consistent(start, goal, circles, portals);
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
  for (const PathPiece& p : path.pieces) {
    EXPECT_LT(std::abs(p.sweep_rad), kPi) << "a U-turn round circle " << p.circle << "\n" << describe(path);
    EXPECT_NE(p.circle, 6) << "wraps left circle 6, passed long before\n" << describe(path);
  }
}

TEST(FunnelPath, PassesACircleOnBothSidesWhereTheChannelWindsRoundItsNeighbour) {
  // Seed 99 case 9287 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000 (circles after
  // make_circles_consistent, numbered by first use). The start lies on the west wall in a thin
  // triangle; the channel runs south, fans round circle 0 counter-clockwise through its three
  // gates (to the pinch where 0 and 3 touch) and leaves north over circle 3. Circle 3 is a right
  // end, but its disk reaches the wall, and the path south from the start passes it on its LEFT
  // before coming round to its gates. The tightener gave every circle the one side of its gates:
  // it inserted 3 on the right there, and the path went round the crowd the other way, missing
  // the first gate and looping twice through the rest (59 m in a 9 m room).
  const Vec2 start{0.0, 4.3852900965351456};
  const Vec2 goal{8.7705801930702911, 4.3852900965351456};
  const std::vector<Circle> circles{
      {{0.37047291683055572, 1.9985501199051998}, 0.54338907345189946},
      {{0.0, 0.0}, 0.0},
      {{1.3439937021982309, 2.2462127378521477}, 0.40665529921153865},
      {{0.99428746999092255, 3.5841566663441724}, 1.1605160638268148},
      {{0.0, 8.7705801930702911}, 0.0},
      {{2.1430832813984955, 6.0957189777355598}, 1.8424462492996492},
      {{1.4947060237173162, 8.5696978721997237}, 1.5081444904833143},
      {{8.7705801930702911, 8.7705801930702911}, 0.0},
      {{3.67629845357843, 7.9863160069155894}, 1.3899779193115527},
      {{6.8907567983301146, 5.182892404713022}, 1.5900195205198484},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {4, 3}, {4, 5}, {4, 6}, {7, 6}, {7, 8}, {7, 9}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
  bool left = false;
  bool right = false;
  for (const PathPiece& p : path.pieces) {
    if (p.circle == 3) (p.sweep_rad > 0.0 ? left : right) = true;
  }
  EXPECT_TRUE(left && right) << "circle 3 is passed on its left, then wrapped through its gates\n" << describe(path);
  EXPECT_LT(path.length_m, 30.0) << describe(path);
}

TEST(FunnelPath, WrapsTheCircleTheStartLiesOnWhereTheGatesFanRoundItByMoreThanHalfATurn) {
  // Seed 1 case 19852 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: the start lies on
  // circle 0 (its radius was clamped to reach it), the left end of the first five gates, which
  // fan round it counter-clockwise by about 280 degrees before the channel leaves north-east. The
  // turn at circle 0 then looks like a small wrong-way one (-80 degrees), and the funnel took the
  // circle back off the path when the apex moved on: the path went straight north, crossing none
  // of the five gates.
  const Vec2 start{0.0, 5.8387420812114224};
  const Vec2 goal{11.677484162422845, 5.8387420812114224};
  const std::vector<Circle> circles{
      {{0.57657474031178291, 5.2344141769506702}, 0.83525483957519975},
      {{-8.0, -6.5057433543890841}, 0.0},
      {{5.6368815827104131, 1.5771477680142878}, 1.5449051206242297},
      {{5.5635256610659667, 1.8878840773483485}, 1.7916638060933137},
      {{3.6561253191989649, 5.5354534403675446}, 1.6904612220082649},
      {{0.62242597607191574, 8.6638943140742342}, 1.8279601299100694},
      {{-8.0, 18.820794155180565}, 0.0},
      {{8.594473277528671, 10.763123358834092}, 2.0789549910651859},
      {{19.677484162422843, 18.820794155180565}, 0.0},
      {{9.2446237957289963, 10.820794155180563}, 1.4414427881876555},
      {{10.621628585894335, 5.6516283379748939}, 1.0723071161725715},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {6, 5}, {6, 7}, {8, 7}, {8, 9}, {8, 10}};
  const FunnelPath path = funnel_path(start, goal, circles, portals);
  expect_planner_properties({start, goal, circles, portals, {}}, path);
  ASSERT_FALSE(path.pieces.empty());
  ASSERT_GE(path.pieces.size(), 2u) << describe(path);
  EXPECT_EQ(path.pieces[0].circle, 0) << "the path starts on circle 0 and wraps it\n" << describe(path);
  EXPECT_GT(path.pieces[0].sweep_rad, kPi) << describe(path);
}

TEST(FunnelPath, GoesRoundAGateEndWhenTheApexSeesItsPortalFromBehind) {
  // Seed 777 case 12961 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000 (circles as plan()
  // passes them, numbered by first use): the channel winds round circle 1, whose circle touches 2's,
  // so that the second portal {2, 1} is a pinch seen from its far side from the start. Its left end
  // 2 looked reachable before 1 (its tangent ends just short of 1), and the path went straight to
  // the pinch, missing the first gate.
  const Vec2 start{0.0, 4.4721359549995796};
  const Vec2 goal{8.9442719099991592, 4.4721359549995796};
  const std::vector<Circle> circles{
      {{0.0, 8.9442719099991592}, 0.0},
      {{1.1470804026707362, 6.8329187648991967}, 0.099292234722652237},
      {{1.2941734021518023, 6.7085783661084539}, 0.093313282508235673},
      {{0.0, 0.0}, 0.0},
      {{2.0734032116712182, 0.73944624536965353}, 0.97220280931057912},
      {{3.833356633157385, 1.9488978059100623}, 1.1632618059650977},
      {{8.9442719099991592, 0.0}, 0.0},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {2, 4}, {5, 4}, {5, 6}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, WrapsTheCircleTheStartIsOnWhenTheTangentsPointOppositeWays) {
  // Seed 207 case 5681 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: the start lies on
  // circle 1 (its radius clamped to it) and the channel goes round 1 first. From the start, the
  // tangent round 1 and the tangent to the next left end 2 point almost exactly opposite ways, and
  // rounding said that 2 did not cross 1: the path went straight to 2 through a closed gate.
  const Vec2 start{0.0, 2.7735009811261455};
  const Vec2 goal{5.547001962252291, 2.7735009811261455};
  const std::vector<Circle> circles{
      {{0.0, 5.547001962252291}, 0.0},
      {{0.30494255435859208, 3.8085886663457234}, 1.0790720446531672},
      {{3.8229979033154202, 3.1438395176081557}, 1.4358721329189514},
      {{0.5644672401248787, 0.98042961963521247}, 1.2290088898464837},
      {{5.547001962252291, 0.0}, 0.0},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {2, 4}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, WrapsTheCircleTheStartIsOnByMoreThanHalfATurnFirst) {
  // Seed 210 case 6161 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: the start lies on
  // circle 1, which the channel goes round by about 280 degrees before leaving for circle 3. The turn
  // to the first end seen from 1 already looked the wrong way by more than a quarter turn; tracked
  // from there, the turn seemed to be a small wrong-way one, circle 1 was taken back off the path,
  // and the path missed the first gate.
  const Vec2 start{0.0, 2.7735009811261455};
  const Vec2 goal{5.547001962252291, 2.7735009811261455};
  const std::vector<Circle> circles{
      {{0.0, 5.547001962252291}, 0.0},
      {{0.63691599150082012, 3.7504545236773259}, 1.166233340516714},
      {{2.8638480403898723, 5.2524268353420913}, 1.4497510859253517},
      {{2.3670080762239101, 0.64810988686434334}, 2.2295983504328065},
      {{0.0, 0.0}, 0.0},
      {{5.547001962252291, 0.0}, 0.0},
      {{5.2292635659437856, 3.0259982926389193}, 0.40584797746185647},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {3, 1}, {3, 4}, {3, 5}, {6, 5}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, DoesNotLeaveTheCircleTheStartIsOnBeforeCrossingItsGate) {
  // Seed 333 case 4162 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: the start lies on
  // right circle 1, and the first gate {0, 1} runs north of it. The tangent to the next left end 2
  // leaves 1 just behind its centre and crosses the line of that gate beyond 1: the path must go
  // round 1 first.
  const Vec2 start{0.0, 3.3709993123162105};
  const Vec2 goal{6.7419986246324211, 3.3709993123162105};
  const std::vector<Circle> circles{
      {{0.0, 6.7419986246324211}, 0.0},
      {{0.15571804283418467, 4.5870740035797661}, 1.2260039818841784},
      {{3.6010010559163907, 4.2871615918497703}, 1.8443843282508694},
      {{0.0, 0.0}, 0.0},
      {{6.7419986246324211, 0.0}, 0.0},
      {{6.367430885397483, 3.559120009670329}, 0.41915437257479776},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {2, 4}, {5, 4}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, SettlesWhereABigCircleOverlapsTwoSmallerSameSideNeighbours) {
  // Seed 5 case 15308 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: left circles 0, 3 and
  // 5 overlap, 3 the biggest. The tightener dropped 0 for 3 and then 5 for 3, each time entering
  // the one dropped: it cycled until its work bound and plan() returned no_path.
  const Vec2 start{0.0, 10.522085616183025};
  const Vec2 goal{21.04417123236605, 10.522085616183025};
  const std::vector<Circle> circles{
      {{1.12404661106416, 17.246502251351703}, 2.126169745628304},
      {{1.7917201328996812, 4.2536541212523744}, 1.4710036085479121},
      {{2.3081270434439625, 13.61328707987864}, 1.2880535448144983},
      {{2.2444064738318423, 19.135081112988583}, 2.1564987610965884},
      {{7.0748061567003582, 20.1395458275097}, 1.6012508117979811},
      {{4.4237667565503873, 20.611525713091027}, 1.0914754857563911},
      {{-8, 28.611525713091027}, 0.0},
      {{29.04417123236605, 28.611525713091027}, 0.0},
      {{18.283980238898199, 20.08989572473633}, 1.3698462752379021},
      {{16.727859466338064, 14.161212817981045}, 2.0242111132821514},
  };
  const std::vector<Portal> portals{{0, 1}, {0, 2}, {3, 2}, {3, 4}, {5, 4}, {6, 4}, {7, 4}, {7, 8}, {7, 9}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, KeepsAWrapOfMoreThanHalfATurnRoundACircleTheGoalIsOn) {
  // Seed 100 case 8089 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: the channel fans
  // round right circle 7 by about 290 degrees to the goal, which lies on that circle (its radius
  // clamped to it). The tangent to the goal turned more than half a turn past the last one tracked,
  // and so looked like a step back: circle 7 was taken off the path, which then missed 4 gates.
  const Vec2 start{0.0, 7.745966692414834};
  const Vec2 goal{15.491933384829668, 7.745966692414834};
  const std::vector<Circle> circles{
      {{0.35802925366557309, 10.88386332773911}, 1.9281387627016764},
      {{0.0, 0.0}, 0.0},
      {{0.48958518169125381, 1.6397651145109668}, 1.4032939509355815},
      {{8.6223177018278445, 4.8652516623532147}, 1.8320953969747646},
      {{13.487899049826922, 1.5259084302153421}, 1.3781193676411487},
      {{14.4533635529646, 4.5982832159119837}, 1.6842460281247411},
      {{15.491933384829668, 0.0}, 0.0},
      {{14.89361532027754, 9.4432411526291808}, 1.7996458261739465},
      {{11.277040859341792, 6.9351531914848472}, 1.6267216557096826},
      {{7.4317235419768695, 11.675965464409792}, 1.707485604630969},
      {{15.491933384829668, 15.491933384829668}, 0.0},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {3, 1}, {3, 4}, {5, 4}, {5, 6}, {5, 7}, {8, 7}, {9, 7}, {10, 7}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

TEST(FunnelPath, LeavesAPinchForwardsRoundTheCircleTheChannelGoesOnRound) {
  // Seed 205 case 11929 of PlanProperties.PathsRun* at DYNCHAN_TEST_COUNT=20000: circles 2 and 4
  // touch at the pinch of portal {2, 4}; from there the channel goes round 4 by more than half a
  // turn. The turn at 4 looked the wrong way and the tangent from the pinch to the next right end
  // ran back through the pinch's portal: 4 was dropped and the path missed the gates round it.
  const Vec2 start{0.0, 7.745966692414834};
  const Vec2 goal{15.491933384829668, 7.745966692414834};
  const std::vector<Circle> circles{
      {{0.0, 15.491933384829668}, 0.0},
      {{0.5138052967389205, 10.332420475404788}, 1.9429842097719301},
      {{5.774148709627914, 13.485752141923081}, 0.86939688018139849},
      {{5.0486304493673266, 10.422890568867009}, 1.7500704452752809},
      {{7.2245383262617624, 14.891793042584668}, 1.1506479347602225},
      {{15.491933384829668, 15.491933384829668}, 0.0},
      {{12.244537180061162, 2.5736948589974866}, 1.8056659169045124},
  };
  const std::vector<Portal> portals{{0, 1}, {2, 1}, {2, 3}, {2, 4}, {0, 4}, {5, 4}, {5, 3}, {5, 6}};
  expect_consistent_planner_properties(start, goal, circles, portals);
}

}  // namespace
}  // namespace dynchan

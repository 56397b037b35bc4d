/*
 * course.h -- the ISO 3888-1 double lane change: cone lanes, cone gates,
 * the reference line a driver follows, and the check of a driven
 * trajectory against the gates.
 *
 * Geometry (ISO 3888-1:1999 as summarised in docs/models.md §3.2; the standard itself is paywalled; projectchrono/chrono
 * demo_VEH_Controller_DLC.cpp and ChaoHuang90/newpath
 * define_manoeuvre2711.m agree on it), b = vehicle width:
 *
 *   section   1        2     3        4     5        6
 *   length    15       30    25       25    15       15   m  (125 m)
 *   lane      1.1b+.25 -     1.2b+.25 -     1.3b+.25 -
 *
 * Sections 1, 3 and 5 are lanes lined with cones; 2 and 4 are the lane
 * changes, 6 the exit.  The course turns LEFT (+y, ISO 8855) into lane 3.
 * x = 0 is the start of section 1; y = 0 is the centre line of lane 1.
 *
 * The 3.5 m offset.  The standard's figure dimensions the offset between
 * two lines of cones; the public implementations disagree which
 * (docs/models.md §3.2).  Default MMD_DATUM_RIGHT_EDGES (after ChaoHuang90): the
 * right-hand cone line of lane 3 lies 3.5 m left of the right-hand cone
 * line of lanes 1 and 5, so lanes 1, 3 and 5 share a right-edge datum and
 * the centre line moves 3.5 + (w3 - w1)/2 = 3.59 m for b = 1.85 m.  Chosen
 * because it is the reading under which the course is what the standard
 * says it is, a test passenger cars pass at 80 km/h: the other reading
 * (MMD_DATUM_LANE1_CENTRE, Chrono: lane 3's right cone line 3.5 m from lane
 * 1's centre line, lanes 1 and 5 centred on y = 0) moves the centre line
 * w3/2 + 3.5 = 4.74 m; less the lanes' slack that is 4.2 m to cover in the
 * 27 m the CG travels between the car leaving lane 1 and entering lane 3,
 * which even bang-bang lateral acceleration does only at 0.87 g at
 * 70 km/h (0.63 g under the default reading): beyond a saloon's grip.
 * The other reading is selectable.
 *
 * Reference line.  The driver follows the centre of each lane and, for each
 * lane change, a quintic S (zero slope and curvature at both ends, so C2)
 * between the two lanes' centres.  The S begins inside the lane it leaves
 * and ends inside the lane it enters, symmetrically, as far as keeps the
 * line within half the lanes' slack ((lane width - b)/2, the smaller of the
 * two) at their last and first gates: a real driver uses the lane too, and
 * a line that changes lanes only between the gates would ask for more
 * lateral acceleration than the car has (3.59 m over 30 m as a quintic is
 * 0.89 g at 70 km/h; the extended S for b = 1.85 m asks 0.42 g and 0.53 g).
 *
 * Gates.  Each lane is lined with cone pairs ("gates") at its start, its
 * end, and evenly in between no more than gate_spacing apart.  A cone line
 * is taken as the lane's edge (cone bodies are not modelled).  The vehicle
 * is the rectangle of its width spanning rear axle to front axle (as the
 * Chrono demo checks its wheel positions; the models give no overhangs).
 * A gate is passed when that rectangle crossed the gate's line and, while
 * it spanned it the first time, its section by that line stayed between
 * the cones.
 */
#ifndef MMD_COURSE_H
#define MMD_COURSE_H

#include <stddef.h>

enum mmd_course_datum {
    MMD_DATUM_RIGHT_EDGES = 0,  /* right cone lines 3.5 m apart (default) */
    MMD_DATUM_LANE1_CENTRE = 1  /* lane 3's right cone line 3.5 m from the
                                   centre line of lane 1                 */
};

#define MMD_COURSE_LANES 3
#define MMD_COURSE_MAX_GATES 64

struct mmd_lane {
    double x0, x1;          /* start and end, m                          */
    double y_right, y_left; /* cone lines, m (y_right < y_left)          */
};

struct mmd_gate {
    double x;               /* m                                         */
    double y_right, y_left; /* the two cones, m                          */
    int lane;               /* 1, 3 or 5: the ISO section                */
};

struct mmd_course {
    double width;           /* vehicle width the lanes were sized for, m */
    double offset;          /* the standard's 3.5 m                      */
    int datum;              /* enum mmd_course_datum                     */
    struct mmd_lane lane[MMD_COURSE_LANES];   /* sections 1, 3, 5       */
    double x_end;           /* end of section 6 (125 m)                  */
    double s_x0[2], s_x1[2];/* where the reference line's two S run, m   */
    size_t n_gates;
    struct mmd_gate gate[MMD_COURSE_MAX_GATES];
};

/* Lay out the course for a vehicle of width b (m), the offset (m) and its
 * datum, with cone gates at most gate_spacing (m) apart.  Returns 0, or -1
 * with a message (values out of range, too many gates). */
int mmd_course_iso3888_1(struct mmd_course *c, double width, double offset,
                         int datum, double gate_spacing, char *err,
                         size_t errlen);

/* "right_edges" / "lane1_centre" <-> enum mmd_course_datum; -1 if none. */
int mmd_course_datum_parse(const char *name);
const char *mmd_course_datum_name(int datum);

/* The reference line (above) at x: y (m), and *slope (dy/dx) if slope is
 * not NULL.  Straight before the first and after the last lane. */
double mmd_course_path(const struct mmd_course *c, double x, double *slope);

/* One pose of the vehicle: CG position, heading, and the rectangle
 * (front axle ahead of the CG, rear axle behind it, half width). */
struct mmd_footprint {
    double front, rear, half_width;   /* m, all > 0 */
};

/* What happened at each gate. */
struct mmd_gate_result {
    int crossed;          /* the footprint spanned the gate line       */
    int done;             /* ... and left it again: later passes (a car
                             spinning back over the line) do not count */
    double clearance;     /* least, while the footprint spanned the
                             line, of the gaps between each cone and the
                             side of the footprint's section facing it,
                             m: < 0 is a cone hit, by how far the car
                             would have had to move; NaN until crossed */
    double t_min;         /* when that least clearance happened, s     */
};

/* Start a check: every gate not crossed. */
void mmd_course_check_init(const struct mmd_course *c,
                           struct mmd_gate_result *res);

/* Account for the vehicle at time t at (x, y, heading psi). */
void mmd_course_check_pose(const struct mmd_course *c,
                           const struct mmd_footprint *fp, double t,
                           double x, double y, double psi,
                           struct mmd_gate_result *res);

/* A gate is passed when crossed with clearance >= 0. */
int mmd_gate_passed(const struct mmd_gate_result *r);

#endif

/* Exact area of a disk inside an axis-aligned rectangle. */
#ifndef CAVEIN_DISK_CELL_OVERLAP_H
#define CAVEIN_DISK_CELL_OVERLAP_H

namespace cavein {

// Area of the disk of radius r centred at the origin that lies in the rectangle
// [x0, x1] x [y0, y1] (coordinates relative to the disk centre).
double disk_rectangle_overlap(double r, double x0, double x1, double y0, double y1);

}    // namespace cavein

#endif

// The N_Vector operations ARKODE runs on the adapter's state, compiled with this project.
//
// Debian 12's libsundials-dev 6.4.1 ships NVECTOR_SERIAL built without optimisation (its loops keep
// the index on the stack: about 14 instructions per element for a copy, 50 per element for a
// five-term linear combination, measured with callgrind). At N = 1e4 discs the state holds ~8e4
// values, and ERKStep makes about ten passes over it per step, so these operations cost more than
// the force evaluations they surround. install_arkode_vector_ops() replaces the element-wise
// operations of a serial vector by loops compiled here (Release: -O3); ARKODE's clones of the
// vector copy its ops table and so inherit them.
//
// Each operation computes what the NVECTOR_SERIAL documentation defines (SUNDIALS 6.4 user guide,
// "Description of the NVECTOR operations"), element by element in index order; reductions add in
// index order, as the serial module does, except the weighted square sums (N_VWrmsNorm, N_VWL2Norm and
// N_VWSqrSumLocal), which add in eight interleaved partial sums (a fixed order: the same bits for every
// thread count; see weighted_square_sum()).
// The linear combination also drops the terms whose coefficient is zero (an exact +0 in every sum)
// and adds the remaining terms left to right, the order of N_VLinearCombination_Serial.
//
// The operations keep a book of what each vector holds (arkode_vector_book.hpp): copies into vectors
// that own their data are only booked, and the last linear combination is remembered. ERKStep forms
// y_n+1 twice with an FSAL table, as the last stage and again as the step's solution
// (erkStep_ComputeSolutions); the second costs nothing. Code that writes or reads a vector's data
// itself goes through the book: N_VGetArrayPointer settles the vector, and the adapter calls
// settle_arkode_vectors() whenever an ARKODE call returns.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

struct _generic_N_Vector;
typedef struct _generic_N_Vector* N_Vector;  // as sundials_nvector.h declares it

namespace dem2d {

// Replaces the element-wise and reduction operations of a serial N_Vector (N_VMake_Serial) by the
// ones of this file. The vector array operations are the module's, after the book has made every
// copy real (ERKStep does not use them).
void install_arkode_vector_ops(N_Vector v);

// Forgets the remembered linear combination and makes every booked copy of a vector that does not own
// its data real (the adapter's y, which it reads and writes directly once ARKODE returns).
void settle_arkode_vectors();
// Forgets the remembered linear combination if values is its z or one of its terms.
void forget_arkode_combination_of(const double* values);

// For tests: runs every replaced operation and its NVECTOR_SERIAL original on the same pseudo-random
// vectors of the given length (aliased and not, with the coefficient cases the module treats apart)
// and returns the names of the cases whose results differ in any bit.
std::vector<std::string> arkode_vector_ops_mismatches(std::size_t length);

}  // namespace dem2d

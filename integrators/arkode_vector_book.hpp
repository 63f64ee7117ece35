// What the adapter's serial N_Vectors hold, kept beside their data, so that ARKODE's whole-state copies
// and its repeated linear combination cost no pass over memory (used by arkode_vector_ops.cpp and the
// adapter; ERKStep never sees it).
//
// 1. Deferred copies. A copy z = x (N_VScale with c = 1) into a vector that owns its data is only
//    booked: z is "a copy of x". Reading z then reads x's data. When x is about to be overwritten,
//    the two data arrays are swapped if both vectors own theirs (z then holds the content, x gets z's
//    old array to overwrite), else the copy is made then. A copy of a copy is booked against the
//    original; a copy whose content is already there (z = x when x is a copy of z) is nothing.
//    ERKStep 6.4 copies the whole state four times in a fixed step: y_n+1 into the interpolant's
//    history, f into ARKODE's f_n, y_n+1 into y_n, and y_n back into the output vector; with the
//    bookkeeping one real copy is left (y_n+1 into y_n: the output vector wraps the adapter's y and
//    is overwritten by the next stage, so it cannot trade arrays).
// 2. Versions. Every write of a vector's content through this bookkeeping gives it a new version, so
//    the adapter can tell that a vector still holds what it held (instead of comparing all values).
// 3. The last linear combination (z = sum c_j x_j): valid until a term's or z's array is written; an
//    identical call then returns at once (ERKStep forms y_n+1 twice with an FSAL table).
// 4. Constant vectors: after N_VConst(c, z), z is known to hold c everywhere until its next write, so
//    a weighted norm with z as weights need not read z's array (ARKODE's unit error weights).
//
// Every operation that writes a vector's array calls overwrite() or modify() first and uses the array
// they return; every read uses read(). Code outside the operations that touches a vector's data must
// call settle() (N_VGetArrayPointer does), or use read() and overwrite() as the adapter's callbacks
// do. Vectors that do not own their data (the adapter's y) are never booked as copies, and copies of
// them are made real by settle_unowned_sources(), which the adapter calls whenever an ARKODE call
// returns (settle_arkode_vectors()). Each adapter owns its book (Owner) and makes it the current one
// for the thread that calls into it (Scope), since ARKODE calls the operations from the thread that
// calls it; a stepper may so be advanced from one thread and then another, and steppers in different
// threads keep apart. Without a Scope a thread uses a book of its own.
#pragma once

#include <cstdint>
#include <memory>

#include "arkode_thread_split.hpp"

struct _generic_N_Vector;
typedef struct _generic_N_Vector* N_Vector;  // as sundials_nvector.h declares it

namespace dem2d::arkode_book {

struct Book;
// A book, owned by one adapter.
class Owner {
 public:
  Owner();
  ~Owner();
  Owner(const Owner&) = delete;
  Owner& operator=(const Owner&) = delete;

 private:
  friend class Scope;
  std::unique_ptr<Book> book_;
};
// While it lives, the operations on this thread use owner's book.
class Scope {
 public:
  explicit Scope(Owner& owner);
  ~Scope();
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;

 private:
  Book* previous_;
};

// The current book's thread split of the state (arkode_thread_split.hpp), which its adapter keeps up to
// date; empty (length 0) for a thread's own book.
ArkodeThreadSplit& thread_split();

// The array that holds v's content: v's own, or that of the vector v is a booked copy of.
const double* read(N_Vector v);
// v's content is about to be replaced without being read: its booked copies get the content first
// (by trading arrays or by a copy), it stops being a copy itself, and it gets a new version. Returns
// v's array, to be written.
double* overwrite(N_Vector v);
// v is about to be read and written in place, or written in part: it gets its content in its own
// array, its copies get theirs, and it gets a new version. Returns v's array.
double* modify(N_Vector v);
// z's content becomes x's: booked when z owns its data, copied now otherwise (nothing when z already
// holds it).
void copy(N_Vector x, N_Vector z);
// Before v is destroyed or gets another array: its copies get the content, v leaves the book.
void release(N_Vector v);
// Before v's data is read or written outside these operations.
void settle(N_Vector v);
// Makes every booked copy of a vector that does not own its data real.
void settle_unowned_sources();
// Makes every booked copy real (before the module's own operations, which read and write arrays).
void settle_all();
// v's array was written outside the book (after settle_all()): a new version.
void written(N_Vector v);
// v's version: changes whenever v's content is written through the book; 0 = unknown (never equal).
std::uint64_t version(N_Vector v);
// Whole-vector copies made so far on this thread (booked copies made real; tests count them).
std::uint64_t copies_made();

// 4. above: z holds c everywhere (its array is written); whether v (or the original v is a copy of)
// still does.
void note_constant(N_Vector z, double c);
bool constant_value(N_Vector v, double* c);

// The last linear combination (3. above).
constexpr int kMaxTerms = 64;
bool combination_matches(const double* z, long n, int m, const double* c, const double* const* x);
void remember_combination(const double* z, long n, int m, const double* c, const double* const* x);
void forget_combination();
void forget_combination_of(const double* values);  // if values is z or one of the terms

}  // namespace dem2d::arkode_book

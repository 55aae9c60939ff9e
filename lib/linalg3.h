/* linalg3.h: small dense 3x3 linear algebra (row-major double[9]). */
#ifndef SPROUT_LINALG3_H
#define SPROUT_LINALG3_H

/* Eigen-decomposition of a symmetric matrix A = V diag(w) V^T by cyclic
 * Jacobi; V's columns are the eigenvectors. */
void sp_sym3_eigen(const double A[9], double w[3], double V[9]);
/* exp(A) - I for symmetric A, accurate for small A (uses expm1). */
void sp_sym3_expm1(const double A[9], double out[9]);
/* The rotation R of the polar decomposition F = R U (det F > 0).
 * Returns -1 if det F <= 0. */
int sp_polar_rotation(const double F[9], double R[9]);
/* C = A B, C = A^T etc. */
void sp_mat3_mul(const double A[9], const double B[9], double C[9]);
/* out = Q A Q^T */
void sp_mat3_rotate(const double Q[9], const double A[9], double out[9]);
double sp_mat3_det(const double A[9]);
/* A symmetric matrix by its 6 distinct entries xx yy zz xy yz xz (each
 * off-diagonal pair averaged: (a + b) / 2 is a itself when a == b), and
 * back */
void sp_sym6_pack(const double A[9], double s[6]);
void sp_sym6_unpack(const double s[6], double A[9]);

#endif

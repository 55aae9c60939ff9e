/*
 * linalg3.c: 3x3 symmetric eigen-decomposition, the matrix exponential of a
 * symmetric matrix (formulation step 5, Phi exponential) and the rotation of a
 * polar decomposition (the rotation Q_e that carries retained residual
 * strain with the tissue).
 */
#include <math.h>
#include <string.h>

#include "linalg3.h"

void sp_sym3_eigen(const double A0[9], double w[3], double V[9])
{
    double A[9];
    memcpy(A, A0, sizeof A);
    A[3] = A[1] = 0.5 * (A0[1] + A0[3]);
    A[6] = A[2] = 0.5 * (A0[2] + A0[6]);
    A[7] = A[5] = 0.5 * (A0[5] + A0[7]);
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(V, I, sizeof I);
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
        double diag = A[0] * A[0] + A[4] * A[4] + A[8] * A[8];
        if (off <= 1e-36 * diag || off == 0)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                double apq = A[3 * p + q];
                if (apq == 0)
                    continue;
                double app = A[3 * p + p], aqq = A[3 * q + q];
                double theta = 0.5 * (aqq - app) / apq;
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                /* A <- J^T A J with J the rotation in the (p,q) plane */
                for (int k = 0; k < 3; k++) {
                    double akp = A[3 * k + p], akq = A[3 * k + q];
                    A[3 * k + p] = c * akp - s * akq;
                    A[3 * k + q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = A[3 * p + k], aqk = A[3 * q + k];
                    A[3 * p + k] = c * apk - s * aqk;
                    A[3 * q + k] = s * apk + c * aqk;
                }
                A[3 * p + q] = A[3 * q + p] = 0;
                for (int k = 0; k < 3; k++) {
                    double vkp = V[3 * k + p], vkq = V[3 * k + q];
                    V[3 * k + p] = c * vkp - s * vkq;
                    V[3 * k + q] = s * vkp + c * vkq;
                }
            }
    }
    w[0] = A[0];
    w[1] = A[4];
    w[2] = A[8];
}

void sp_sym3_expm1(const double A[9], double out[9])
{
    /* isotropic growth (a multiple of I) is the common case: no eigen-
     * decomposition needed */
    if (A[1] == 0 && A[2] == 0 && A[3] == 0 && A[5] == 0 && A[6] == 0 && A[7] == 0) {
        memset(out, 0, 9 * sizeof *out);
        out[0] = expm1(A[0]);
        out[4] = expm1(A[4]);
        out[8] = expm1(A[8]);
        return;
    }
    double w[3], V[9];
    sp_sym3_eigen(A, w, V);
    double e[3] = {expm1(w[0]), expm1(w[1]), expm1(w[2])};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = V[3 * i + 0] * e[0] * V[3 * j + 0] + V[3 * i + 1] * e[1] * V[3 * j + 1] +
                             V[3 * i + 2] * e[2] * V[3 * j + 2];
}

void sp_mat3_mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            T[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(C, T, sizeof T);
}

void sp_mat3_rotate(const double Q[9], const double A[9], double out[9])
{
    double T[9], Qt[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            Qt[3 * i + j] = Q[3 * j + i];
    sp_mat3_mul(Q, A, T);
    sp_mat3_mul(T, Qt, out);
}

double sp_mat3_det(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

int sp_polar_rotation(const double F[9], double R[9])
{
    if (!(sp_mat3_det(F) > 0))
        return -1;
    /* U^-1 = V diag(1/sqrt(w)) V^T with F^T F = V diag(w) V^T; R = F U^-1 */
    double C[9], w[3], V[9], Ui[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = F[i] * F[j] + F[3 + i] * F[3 + j] + F[6 + i] * F[6 + j];
    sp_sym3_eigen(C, w, V);
    for (int k = 0; k < 3; k++)
        w[k] = 1 / sqrt(w[k]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            Ui[3 * i + j] = V[3 * i] * w[0] * V[3 * j] + V[3 * i + 1] * w[1] * V[3 * j + 1] +
                            V[3 * i + 2] * w[2] * V[3 * j + 2];
    sp_mat3_mul(F, Ui, R);
    return 0;
}

static const int SYM6_I[6] = {0, 4, 8, 1, 5, 2}, SYM6_J[6] = {0, 4, 8, 3, 7, 6};

void sp_sym6_pack(const double A[9], double s[6])
{
    for (int c = 0; c < 6; c++)
        s[c] = c < 3 ? A[SYM6_I[c]] : 0.5 * (A[SYM6_I[c]] + A[SYM6_J[c]]);
}

void sp_sym6_unpack(const double s[6], double A[9])
{
    for (int c = 0; c < 6; c++)
        A[SYM6_I[c]] = A[SYM6_J[c]] = s[c];
}

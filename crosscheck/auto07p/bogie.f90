! The Cooperrider bogie of docs/model.md for AUTO-07p: an independent implementation of the
! printed model (written from docs/model.md, not from bifur's Rust code), for a side-by-side
! check of the Hopf point and the fold of the periodic branch. PAR(1) = v [m/s].
! AUTO differentiates it by finite differences (JAC = 0).

      SUBROUTINE FT(X, F)
      IMPLICIT NONE
      DOUBLE PRECISION, INTENT(IN) :: X
      DOUBLE PRECISION, INTENT(OUT) :: F
      DOUBLE PRECISION, PARAMETER :: B = 0.910685D-2, DELTA = 0.0091D0, K0 = 14.60D6
      DOUBLE PRECISION, PARAMETER :: ALPHA = 0.1474128791D-3, BETA = 1.016261260D0
      DOUBLE PRECISION, PARAMETER :: KAPPA = 1.793756792D0, XF = 0.9138788366D-2
      DOUBLE PRECISION AX
      AX = ABS(X)
      IF (AX < B) THEN
         F = EXP(-ALPHA / (AX - XF)) - BETA - KAPPA * AX
      ELSE
         F = K0 * (AX - DELTA)
      END IF
      IF (X < 0.0D0) F = -F
      END SUBROUTINE FT

      SUBROUTINE CREEP(XIX, XIY, FX, FY)
      IMPLICIT NONE
      DOUBLE PRECISION, INTENT(IN) :: XIX, XIY
      DOUBLE PRECISION, INTENT(OUT) :: FX, FY
      DOUBLE PRECISION, PARAMETER :: PHI = 0.60252D0, PSI = 0.54219D0
      DOUBLE PRECISION, PARAMETER :: GPIAB = 6.563D6, MUN = 1.0D4
      DOUBLE PRECISION XIR, U, G
      XIR = SQRT((XIX / PHI)**2 + (XIY / PSI)**2)
      U = GPIAB / MUN * XIR
      IF (U < 3.0D0) THEN
         G = GPIAB * (1.0D0 - U / 3.0D0 + U * U / 27.0D0)
      ELSE
         G = MUN / XIR
      END IF
      FX = XIX / PHI * G
      FY = XIY / PSI * G
      END SUBROUTINE CREEP

      SUBROUTINE FUNC(NDIM, U, ICP, PAR, IJAC, F, DFDU, DFDP)
      IMPLICIT NONE
      INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
      DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
      DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
      DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
      DOUBLE PRECISION, PARAMETER :: M = 4963.0D0, RI = 8135.0D0, H = 1.5D0, A = 0.7163D0
      DOUBLE PRECISION, PARAMETER :: D2 = 29200.0D0, K4 = 0.1823D6, K6 = 2.710D6
      DOUBLE PRECISION, PARAMETER :: LAMBDA = 0.05D0, R0 = 0.4572D0
      DOUBLE PRECISION V, Q1, Q2, Q1D, Q2D, HA, X1, Y1, X2, Y2
      DOUBLE PRECISION FX1, FY1, FX2, FY2, T1, T2
      V = PAR(1)
      Q1 = U(1)
      Q2 = U(2)
      Q1D = U(3)
      Q2D = U(4)
      HA = H * A
      X1 = Q1D / V + HA * Q2D / V - Q2
      Y1 = A * Q2D / V + LAMBDA / R0 * (Q1 + HA * Q2)
      X2 = Q1D / V - HA * Q2D / V - Q2
      Y2 = A * Q2D / V + LAMBDA / R0 * (Q1 - HA * Q2)
      CALL CREEP(X1, Y1, FX1, FY1)
      CALL CREEP(X2, Y2, FX2, FY2)
      CALL FT(Q1 + HA * Q2, T1)
      CALL FT(Q1 - HA * Q2, T2)
      F(1) = Q1D
      F(2) = Q2D
      F(3) = (-2.0D0 * D2 * Q1D - 2.0D0 * K4 * Q1 - 2.0D0 * (FX1 + FX2) - T1 - T2) / M
      F(4) = (-K6 * Q2 - 2.0D0 * HA * (FX1 - FX2) - 2.0D0 * A * (FY1 + FY2) - HA * (T1 - T2)) / RI
      END SUBROUTINE FUNC

      SUBROUTINE STPNT(NDIM, U, PAR, T)
      IMPLICIT NONE
      INTEGER, INTENT(IN) :: NDIM
      DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
      DOUBLE PRECISION, INTENT(IN) :: T
      U(1:4) = 0.0D0
      PAR(1) = 60.0D0
      END SUBROUTINE STPNT

      SUBROUTINE BCND
      END SUBROUTINE BCND

      SUBROUTINE ICND
      END SUBROUTINE ICND

      SUBROUTINE FOPT
      END SUBROUTINE FOPT

      SUBROUTINE PVLS
      END SUBROUTINE PVLS

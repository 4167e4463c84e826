! my_umat.f90: a linear elastic UMAT (PROPS = E [Pa], nu), the smallest law a host can call.
! Abaqus convention: stress and strain tension-positive, engineering shear strains,
! components 11, 22, 33, 12 (NDI = 3, NSHR = 1 in plane strain).
subroutine umat(stress, statev, ddsdde, sse, spd, scd, rpl, ddsddt, drplde, drpldt, &
                stran, dstran, time, dtime, temp, dtemp, predef, dpred, cmname, ndi, nshr, &
                ntens, nstatv, props, nprops, coords, drot, pnewdt, celent, dfgrd0, dfgrd1, &
                noel, npt, layer, kspt, jstep, kinc)
  implicit none
  character(len=80) :: cmname
  integer :: ndi, nshr, ntens, nstatv, nprops, noel, npt, layer, kspt, jstep(4), kinc
  double precision :: stress(ntens), statev(*), ddsdde(ntens, ntens), sse, spd, scd, rpl
  double precision :: ddsddt(ntens), drplde(ntens), drpldt, stran(ntens), dstran(ntens)
  double precision :: time(2), dtime, temp, dtemp, predef(1), dpred(1), props(nprops)
  double precision :: coords(3), drot(3, 3), pnewdt, celent, dfgrd0(3, 3), dfgrd1(3, 3)
  double precision :: e, nu, lam, mu
  integer :: i, j
  e = props(1)
  nu = props(2)
  lam = e * nu / ((1 + nu) * (1 - 2 * nu))
  mu = e / (2 * (1 + nu))
  ddsdde = 0
  do i = 1, ndi
    do j = 1, ndi
      ddsdde(i, j) = lam
    end do
    ddsdde(i, i) = lam + 2 * mu
  end do
  do i = ndi + 1, ntens
    ddsdde(i, i) = mu
  end do
  stress = stress + matmul(ddsdde, dstran)
end subroutine umat

<?xml version="1.0"?>
<!-- Four 20-joint arms on one base: 80 coordinates, wider than ik.kernel.EXPLICIT_WIDTH. -->
<robot name="octopus80">
  <link name="base"/>
  <link name="a0_l0"/>
  <joint name="a0_j0" type="revolute"><parent link="base"/><child link="a0_l0"/><origin xyz="0.05 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l1"/>
  <joint name="a0_j1" type="revolute"><parent link="a0_l0"/><child link="a0_l1"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l2"/>
  <joint name="a0_j2" type="revolute"><parent link="a0_l1"/><child link="a0_l2"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l3"/>
  <joint name="a0_j3" type="revolute"><parent link="a0_l2"/><child link="a0_l3"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l4"/>
  <joint name="a0_j4" type="revolute"><parent link="a0_l3"/><child link="a0_l4"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l5"/>
  <joint name="a0_j5" type="revolute"><parent link="a0_l4"/><child link="a0_l5"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l6"/>
  <joint name="a0_j6" type="revolute"><parent link="a0_l5"/><child link="a0_l6"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l7"/>
  <joint name="a0_j7" type="revolute"><parent link="a0_l6"/><child link="a0_l7"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l8"/>
  <joint name="a0_j8" type="revolute"><parent link="a0_l7"/><child link="a0_l8"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l9"/>
  <joint name="a0_j9" type="revolute"><parent link="a0_l8"/><child link="a0_l9"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l10"/>
  <joint name="a0_j10" type="revolute"><parent link="a0_l9"/><child link="a0_l10"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l11"/>
  <joint name="a0_j11" type="revolute"><parent link="a0_l10"/><child link="a0_l11"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l12"/>
  <joint name="a0_j12" type="revolute"><parent link="a0_l11"/><child link="a0_l12"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l13"/>
  <joint name="a0_j13" type="revolute"><parent link="a0_l12"/><child link="a0_l13"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l14"/>
  <joint name="a0_j14" type="revolute"><parent link="a0_l13"/><child link="a0_l14"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l15"/>
  <joint name="a0_j15" type="revolute"><parent link="a0_l14"/><child link="a0_l15"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l16"/>
  <joint name="a0_j16" type="revolute"><parent link="a0_l15"/><child link="a0_l16"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l17"/>
  <joint name="a0_j17" type="revolute"><parent link="a0_l16"/><child link="a0_l17"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l18"/>
  <joint name="a0_j18" type="revolute"><parent link="a0_l17"/><child link="a0_l18"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a0_l19"/>
  <joint name="a0_j19" type="revolute"><parent link="a0_l18"/><child link="a0_l19"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l0"/>
  <joint name="a1_j0" type="revolute"><parent link="base"/><child link="a1_l0"/><origin xyz="-0.05 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l1"/>
  <joint name="a1_j1" type="revolute"><parent link="a1_l0"/><child link="a1_l1"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l2"/>
  <joint name="a1_j2" type="revolute"><parent link="a1_l1"/><child link="a1_l2"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l3"/>
  <joint name="a1_j3" type="revolute"><parent link="a1_l2"/><child link="a1_l3"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l4"/>
  <joint name="a1_j4" type="revolute"><parent link="a1_l3"/><child link="a1_l4"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l5"/>
  <joint name="a1_j5" type="revolute"><parent link="a1_l4"/><child link="a1_l5"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l6"/>
  <joint name="a1_j6" type="revolute"><parent link="a1_l5"/><child link="a1_l6"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l7"/>
  <joint name="a1_j7" type="revolute"><parent link="a1_l6"/><child link="a1_l7"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l8"/>
  <joint name="a1_j8" type="revolute"><parent link="a1_l7"/><child link="a1_l8"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l9"/>
  <joint name="a1_j9" type="revolute"><parent link="a1_l8"/><child link="a1_l9"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l10"/>
  <joint name="a1_j10" type="revolute"><parent link="a1_l9"/><child link="a1_l10"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l11"/>
  <joint name="a1_j11" type="revolute"><parent link="a1_l10"/><child link="a1_l11"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l12"/>
  <joint name="a1_j12" type="revolute"><parent link="a1_l11"/><child link="a1_l12"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l13"/>
  <joint name="a1_j13" type="revolute"><parent link="a1_l12"/><child link="a1_l13"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l14"/>
  <joint name="a1_j14" type="revolute"><parent link="a1_l13"/><child link="a1_l14"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l15"/>
  <joint name="a1_j15" type="revolute"><parent link="a1_l14"/><child link="a1_l15"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l16"/>
  <joint name="a1_j16" type="revolute"><parent link="a1_l15"/><child link="a1_l16"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l17"/>
  <joint name="a1_j17" type="revolute"><parent link="a1_l16"/><child link="a1_l17"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l18"/>
  <joint name="a1_j18" type="revolute"><parent link="a1_l17"/><child link="a1_l18"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a1_l19"/>
  <joint name="a1_j19" type="revolute"><parent link="a1_l18"/><child link="a1_l19"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l0"/>
  <joint name="a2_j0" type="revolute"><parent link="base"/><child link="a2_l0"/><origin xyz="0 0.05 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l1"/>
  <joint name="a2_j1" type="revolute"><parent link="a2_l0"/><child link="a2_l1"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l2"/>
  <joint name="a2_j2" type="revolute"><parent link="a2_l1"/><child link="a2_l2"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l3"/>
  <joint name="a2_j3" type="revolute"><parent link="a2_l2"/><child link="a2_l3"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l4"/>
  <joint name="a2_j4" type="revolute"><parent link="a2_l3"/><child link="a2_l4"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l5"/>
  <joint name="a2_j5" type="revolute"><parent link="a2_l4"/><child link="a2_l5"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l6"/>
  <joint name="a2_j6" type="revolute"><parent link="a2_l5"/><child link="a2_l6"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l7"/>
  <joint name="a2_j7" type="revolute"><parent link="a2_l6"/><child link="a2_l7"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l8"/>
  <joint name="a2_j8" type="revolute"><parent link="a2_l7"/><child link="a2_l8"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l9"/>
  <joint name="a2_j9" type="revolute"><parent link="a2_l8"/><child link="a2_l9"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l10"/>
  <joint name="a2_j10" type="revolute"><parent link="a2_l9"/><child link="a2_l10"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l11"/>
  <joint name="a2_j11" type="revolute"><parent link="a2_l10"/><child link="a2_l11"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l12"/>
  <joint name="a2_j12" type="revolute"><parent link="a2_l11"/><child link="a2_l12"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l13"/>
  <joint name="a2_j13" type="revolute"><parent link="a2_l12"/><child link="a2_l13"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l14"/>
  <joint name="a2_j14" type="revolute"><parent link="a2_l13"/><child link="a2_l14"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l15"/>
  <joint name="a2_j15" type="revolute"><parent link="a2_l14"/><child link="a2_l15"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l16"/>
  <joint name="a2_j16" type="revolute"><parent link="a2_l15"/><child link="a2_l16"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l17"/>
  <joint name="a2_j17" type="revolute"><parent link="a2_l16"/><child link="a2_l17"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l18"/>
  <joint name="a2_j18" type="revolute"><parent link="a2_l17"/><child link="a2_l18"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a2_l19"/>
  <joint name="a2_j19" type="revolute"><parent link="a2_l18"/><child link="a2_l19"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l0"/>
  <joint name="a3_j0" type="revolute"><parent link="base"/><child link="a3_l0"/><origin xyz="0 -0.05 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l1"/>
  <joint name="a3_j1" type="revolute"><parent link="a3_l0"/><child link="a3_l1"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l2"/>
  <joint name="a3_j2" type="revolute"><parent link="a3_l1"/><child link="a3_l2"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l3"/>
  <joint name="a3_j3" type="revolute"><parent link="a3_l2"/><child link="a3_l3"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l4"/>
  <joint name="a3_j4" type="revolute"><parent link="a3_l3"/><child link="a3_l4"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l5"/>
  <joint name="a3_j5" type="revolute"><parent link="a3_l4"/><child link="a3_l5"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l6"/>
  <joint name="a3_j6" type="revolute"><parent link="a3_l5"/><child link="a3_l6"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l7"/>
  <joint name="a3_j7" type="revolute"><parent link="a3_l6"/><child link="a3_l7"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l8"/>
  <joint name="a3_j8" type="revolute"><parent link="a3_l7"/><child link="a3_l8"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l9"/>
  <joint name="a3_j9" type="revolute"><parent link="a3_l8"/><child link="a3_l9"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l10"/>
  <joint name="a3_j10" type="revolute"><parent link="a3_l9"/><child link="a3_l10"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l11"/>
  <joint name="a3_j11" type="revolute"><parent link="a3_l10"/><child link="a3_l11"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l12"/>
  <joint name="a3_j12" type="revolute"><parent link="a3_l11"/><child link="a3_l12"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l13"/>
  <joint name="a3_j13" type="revolute"><parent link="a3_l12"/><child link="a3_l13"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l14"/>
  <joint name="a3_j14" type="revolute"><parent link="a3_l13"/><child link="a3_l14"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l15"/>
  <joint name="a3_j15" type="revolute"><parent link="a3_l14"/><child link="a3_l15"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l16"/>
  <joint name="a3_j16" type="revolute"><parent link="a3_l15"/><child link="a3_l16"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l17"/>
  <joint name="a3_j17" type="revolute"><parent link="a3_l16"/><child link="a3_l17"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l18"/>
  <joint name="a3_j18" type="revolute"><parent link="a3_l17"/><child link="a3_l18"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="a3_l19"/>
  <joint name="a3_j19" type="revolute"><parent link="a3_l18"/><child link="a3_l19"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
</robot>

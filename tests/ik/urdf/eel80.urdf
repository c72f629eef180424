<?xml version="1.0"?>
<!-- One 80-joint chain: a pin or drag on it moves one group of 60-80 joints, where level 2
     takes the low-rank form of W D W (the octopus's pins take the grouped explicit one). -->
<robot name="eel80">
  <link name="base"/>
  <link name="l0"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="l0"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l1"/>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l2"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l3"/>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l4"/>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l5"/>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l6"/>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l7"/>
  <joint name="j7" type="revolute"><parent link="l6"/><child link="l7"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l8"/>
  <joint name="j8" type="revolute"><parent link="l7"/><child link="l8"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l9"/>
  <joint name="j9" type="revolute"><parent link="l8"/><child link="l9"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l10"/>
  <joint name="j10" type="revolute"><parent link="l9"/><child link="l10"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l11"/>
  <joint name="j11" type="revolute"><parent link="l10"/><child link="l11"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l12"/>
  <joint name="j12" type="revolute"><parent link="l11"/><child link="l12"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l13"/>
  <joint name="j13" type="revolute"><parent link="l12"/><child link="l13"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l14"/>
  <joint name="j14" type="revolute"><parent link="l13"/><child link="l14"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l15"/>
  <joint name="j15" type="revolute"><parent link="l14"/><child link="l15"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l16"/>
  <joint name="j16" type="revolute"><parent link="l15"/><child link="l16"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l17"/>
  <joint name="j17" type="revolute"><parent link="l16"/><child link="l17"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l18"/>
  <joint name="j18" type="revolute"><parent link="l17"/><child link="l18"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l19"/>
  <joint name="j19" type="revolute"><parent link="l18"/><child link="l19"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l20"/>
  <joint name="j20" type="revolute"><parent link="l19"/><child link="l20"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l21"/>
  <joint name="j21" type="revolute"><parent link="l20"/><child link="l21"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l22"/>
  <joint name="j22" type="revolute"><parent link="l21"/><child link="l22"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l23"/>
  <joint name="j23" type="revolute"><parent link="l22"/><child link="l23"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l24"/>
  <joint name="j24" type="revolute"><parent link="l23"/><child link="l24"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l25"/>
  <joint name="j25" type="revolute"><parent link="l24"/><child link="l25"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l26"/>
  <joint name="j26" type="revolute"><parent link="l25"/><child link="l26"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l27"/>
  <joint name="j27" type="revolute"><parent link="l26"/><child link="l27"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l28"/>
  <joint name="j28" type="revolute"><parent link="l27"/><child link="l28"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l29"/>
  <joint name="j29" type="revolute"><parent link="l28"/><child link="l29"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l30"/>
  <joint name="j30" type="revolute"><parent link="l29"/><child link="l30"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l31"/>
  <joint name="j31" type="revolute"><parent link="l30"/><child link="l31"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l32"/>
  <joint name="j32" type="revolute"><parent link="l31"/><child link="l32"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l33"/>
  <joint name="j33" type="revolute"><parent link="l32"/><child link="l33"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l34"/>
  <joint name="j34" type="revolute"><parent link="l33"/><child link="l34"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l35"/>
  <joint name="j35" type="revolute"><parent link="l34"/><child link="l35"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l36"/>
  <joint name="j36" type="revolute"><parent link="l35"/><child link="l36"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l37"/>
  <joint name="j37" type="revolute"><parent link="l36"/><child link="l37"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l38"/>
  <joint name="j38" type="revolute"><parent link="l37"/><child link="l38"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l39"/>
  <joint name="j39" type="revolute"><parent link="l38"/><child link="l39"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l40"/>
  <joint name="j40" type="revolute"><parent link="l39"/><child link="l40"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l41"/>
  <joint name="j41" type="revolute"><parent link="l40"/><child link="l41"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l42"/>
  <joint name="j42" type="revolute"><parent link="l41"/><child link="l42"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l43"/>
  <joint name="j43" type="revolute"><parent link="l42"/><child link="l43"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l44"/>
  <joint name="j44" type="revolute"><parent link="l43"/><child link="l44"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l45"/>
  <joint name="j45" type="revolute"><parent link="l44"/><child link="l45"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l46"/>
  <joint name="j46" type="revolute"><parent link="l45"/><child link="l46"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l47"/>
  <joint name="j47" type="revolute"><parent link="l46"/><child link="l47"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l48"/>
  <joint name="j48" type="revolute"><parent link="l47"/><child link="l48"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l49"/>
  <joint name="j49" type="revolute"><parent link="l48"/><child link="l49"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l50"/>
  <joint name="j50" type="revolute"><parent link="l49"/><child link="l50"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l51"/>
  <joint name="j51" type="revolute"><parent link="l50"/><child link="l51"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l52"/>
  <joint name="j52" type="revolute"><parent link="l51"/><child link="l52"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l53"/>
  <joint name="j53" type="revolute"><parent link="l52"/><child link="l53"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l54"/>
  <joint name="j54" type="revolute"><parent link="l53"/><child link="l54"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l55"/>
  <joint name="j55" type="revolute"><parent link="l54"/><child link="l55"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l56"/>
  <joint name="j56" type="revolute"><parent link="l55"/><child link="l56"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l57"/>
  <joint name="j57" type="revolute"><parent link="l56"/><child link="l57"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l58"/>
  <joint name="j58" type="revolute"><parent link="l57"/><child link="l58"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l59"/>
  <joint name="j59" type="revolute"><parent link="l58"/><child link="l59"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l60"/>
  <joint name="j60" type="revolute"><parent link="l59"/><child link="l60"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l61"/>
  <joint name="j61" type="revolute"><parent link="l60"/><child link="l61"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l62"/>
  <joint name="j62" type="revolute"><parent link="l61"/><child link="l62"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l63"/>
  <joint name="j63" type="revolute"><parent link="l62"/><child link="l63"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l64"/>
  <joint name="j64" type="revolute"><parent link="l63"/><child link="l64"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l65"/>
  <joint name="j65" type="revolute"><parent link="l64"/><child link="l65"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l66"/>
  <joint name="j66" type="revolute"><parent link="l65"/><child link="l66"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l67"/>
  <joint name="j67" type="revolute"><parent link="l66"/><child link="l67"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l68"/>
  <joint name="j68" type="revolute"><parent link="l67"/><child link="l68"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l69"/>
  <joint name="j69" type="revolute"><parent link="l68"/><child link="l69"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l70"/>
  <joint name="j70" type="revolute"><parent link="l69"/><child link="l70"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l71"/>
  <joint name="j71" type="revolute"><parent link="l70"/><child link="l71"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l72"/>
  <joint name="j72" type="revolute"><parent link="l71"/><child link="l72"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l73"/>
  <joint name="j73" type="revolute"><parent link="l72"/><child link="l73"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l74"/>
  <joint name="j74" type="revolute"><parent link="l73"/><child link="l74"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l75"/>
  <joint name="j75" type="revolute"><parent link="l74"/><child link="l75"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l76"/>
  <joint name="j76" type="revolute"><parent link="l75"/><child link="l76"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l77"/>
  <joint name="j77" type="revolute"><parent link="l76"/><child link="l77"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l78"/>
  <joint name="j78" type="revolute"><parent link="l77"/><child link="l78"/><origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
  <link name="l79"/>
  <joint name="j79" type="revolute"><parent link="l78"/><child link="l79"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
</robot>

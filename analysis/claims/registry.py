"""The registry: each claim of docs/spec.md §4 with the paper's words, its figures, the paper's
number (shown beside ours) and the function that checks it (one module per family)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from analysis.claims import crushing, curves, envelope, height, roses
from analysis.claims.ensemble import Ensemble
from analysis.claims.verdict import Verdict


@dataclass
class Claim:
    id: str
    section: str
    spec: str
    words: str
    figures: tuple[str, ...]
    evaluate: Callable[[Ensemble, dict], Verdict]
    paper: str


CLAIMS = [
    Claim("C1", "3.1", "Crushed count grows with shear displacement and with axial stress",
          "the number of crushed particles increased with the increase of the shear displacement and axial "
          "pressure", ("fig09_size_classes", "fig07_crushed_3d"), crushing.c1,
          "grows with displacement and stress"),
    Claim("C2", "3.1", "Crushed count falls as q0 rises",
          "After shearing under the same axial stress, the larger value of q0 was, the smaller number of "
          "particles crushed.", ("fig09_size_classes",), crushing.c2,
          "fewer crushed for larger q0"),
    Claim("C3", "3.1", "q0 > 4.5 MPa: more than 90 % of the particles uncrushed",
          "When q0 was larger than 4.5 MPa, more than 90% of the particles were uncrushed.",
          ("fig09_size_classes",), crushing.c3,
          "> 90 % uncrushed"),
    Claim("C4", "3.1", "q0 = 3.0 MPa at 250 kPa: almost all particles crushed, about 20 % crushed twice; "
          "more secondary crushing at 300 kPa",
          "While q0 was equal to 3.0 MPa, almost all the particles were crushed when shearing under an axial "
          "pressure of 250 kPa. Besides, approximately 20% of the particles were crushed twice in this case. "
          "When sheared under the axial stress was 300 kPa, the number of particles that underwent secondary "
          "crushing increased.", ("fig09_size_classes",), crushing.c4,
          "almost all crushed, ≈ 20 % twice, more at 300 kPa"),
    Claim("C5", "3.2", "Curves of one axial stress coincide early and separate where crushing starts; weaker "
          "particles separate earlier",
          "for a certain axial stress shearing, the curves overlapped in the early stage of shearing, and then "
          "separated. This separation point implied particles began to crush. Besides, the smaller the "
          "characteristic strength was, the earlier the separation point was observed",
          ("fig10_shear_stress",), curves.c5,
          "overlap early, separate at crushing, weaker earlier"),
    Claim("C6", "3.2", "Peak shear strength is lower for smaller q0",
          "the smaller the characteristic strength was, the earlier the separation point was observed, and the "
          "smaller the peak strength was.", ("fig10_shear_stress", "fig11_envelopes"), curves.c6,
          "lower peak for smaller q0"),
    Claim("C7", "3.2", "The displacement at which crushing starts is close to the displacement at peak shear stress",
          "the shear displacement at particle crushing was close to the shear displacement at the peak shear "
          "stress.", ("fig10_shear_stress",), curves.c7,
          "onset close to peak"),
    Claim("C8", "3.2", "Crushing starts earlier as the axial stress rises",
          "the shear displacement at particles started to crush decreased as the axial stress increased, and "
          "the overlapping part of the shear curves was reduced",
          ("fig10_shear_stress",), curves.c8,
          "onset and overlap shorter at higher stress"),
    Claim("C9", "3.3", "The envelope is linear for unbreakable particles and increasingly nonlinear as q0 falls",
          "When particles were unable to crush, the strength envelope showed as a straight line. For crushable "
          "particles, an obvious nonlinear relationship was observed between the axial stress and shear "
          "strength, which became more serious for particles with a smaller value of characteristic strength.",
          ("fig11_envelopes",), envelope.c9,
          "unbreakable straight, crushable bend (more for smaller q0)"),
    Claim("C10", "3.4", "All specimens contract; more for smaller q0 and for larger axial stress",
          "All the specimens exhibited shear shrinkage [...] a larger amount of volumetric shrinkage was observed "
          "for specimens with smaller particle characteristic strength. For particles with the same "
          "characteristic strength, the larger the axial stress was, the more obvious volumetric shrinkage was.",
          ("fig12_height_change",), height.c10,
          "all contract, more for smaller q0 and larger σ"),
    Claim("C11", "3.4", "q0 = 5.5 MPa: final height change similar across axial stresses; q0 = 3.0 MPa: spread up "
          "to about 6.5 mm",
          "For shearing on the particles with the largest characteristic strength (q0=5.5 MPa), the specimen "
          "height after shearing under different axial stress was similar to 7.2 mm. While, for shearing on the "
          "particles with the smallest characteristic strength (q0=3.0 MPa), the maximum height difference "
          "between different tests was 6.5 mm.", ("fig12_height_change",), height.c11,
          "q5.50 similar, ≈ 7.2 mm; q3.00 spread 6.5 mm"),
    Claim("C12", "3.5", "Contact force anisotropy falls during shear and is lower with more crushing; identical "
          "fabric at 0 % for all groups",
          "In the initial stage of the shear test, there was no particle crushing, and the contact force fabric "
          "of the particles with different strengths was the same. [...] As the shear test progressed, the "
          "anisotropy of the contact forces decreased. [...] particle crushing not only reduced the contact "
          "forces value but also reduced the anisotropy of the contact forces.",
          ("fig13_rose_vertical", "fig14_rose_horizontal"), roses.c12,
          "anisotropy falls; lower with crushing; same at 0 %"),
    Claim("C13", "3.5", "Contact forces are larger for stronger particles",
          "Comparing particles with different strengths, the higher the particle strength was, the larger the "
          "contact force was", ("fig13_rose_vertical", "fig14_rose_horizontal"), roses.c13,
          "larger forces for stronger particles"),
    Claim("C14", "3.1", "Crushed particles lie mainly along the box diagonal and the shear plane",
          "particle crushing was mainly along the diagonal of the shear box. [...] these crushed particles were "
          "mainly located along the diagonal line and the shear surface (Fig. 8(b)).",
          ("fig07_crushed_3d", "fig08_crushed_section"), crushing.c14,
          "mainly along the diagonal and shear plane"),
]

//! The study's tables as CSV text (the caller writes the files): restored
//! quality per design and distance, the depth-map scene per layer, the
//! noise regimes and every candidate of the searches.

use super::EdofStudy;
use aperture::edof::study::QualityRow;

const QUALITY_HEADER: &str = "design,distance_m,w20_waves,psnr_db,ssim\n";

fn quality_line(name: &str, q: &QualityRow) -> String {
    format!(
        "{},{:.8e},{:.6},{:.4},{:.6}\n",
        name, q.distance_m, q.w20_waves, q.psnr_db, q.ssim
    )
}

impl EdofStudy {
    /// `design,distance_m,w20_waves,psnr_db,ssim`: the planar scene at
    /// every distance, per design.
    pub fn quality_csv(&self) -> String {
        let mut t = String::from(QUALITY_HEADER);
        for (c, sc) in self.candidates.iter().zip(&self.scored) {
            for s in sc {
                t.push_str(&quality_line(&c.name, &s.row));
            }
        }
        t
    }

    /// The same columns for the depth-map scene, one row per layer scored
    /// over its own pixels (`None` without a depth map).
    pub fn depth_quality_csv(&self) -> Option<String> {
        let ds = self.depth_scores.as_ref()?;
        let mut t = String::from(QUALITY_HEADER);
        for (c, d) in self.candidates.iter().zip(ds) {
            for l in &d.layers {
                t.push_str(&quality_line(&c.name, &l.row));
            }
        }
        Some(t)
    }

    /// `design,full_well_e,read_noise_e,worst_psnr_db`: the regime sweep.
    pub fn regimes_csv(&self) -> String {
        let mut t = String::from("design,full_well_e,read_noise_e,worst_psnr_db\n");
        for r in &self.regimes {
            t.push_str(&format!(
                "{},{},{},{:.4}\n",
                self.candidates[r.design].name, r.full_well_e, r.read_noise_e, r.worst_psnr_db
            ));
        }
        t
    }

    /// `design,parameter,value,worst_psnr_db`: every searched candidate.
    pub fn search_csv(&self) -> String {
        let mut t = String::from("design,parameter,value,worst_psnr_db\n");
        for s in &self.search {
            t.push_str(&format!(
                "{},{},{:.6},{:.4}\n",
                s.kind, s.parameter, s.value, s.worst_psnr_db
            ));
        }
        t
    }
}

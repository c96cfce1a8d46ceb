//! The study's tables as CSV text (the caller writes the files): restored
//! quality per design and distance, the depth-map scene per layer, the
//! noise regimes and every candidate of the searches; and which files the
//! study writes (the tables by name, the measured/restored image pairs).

use super::EdofStudy;
use aperture::edof::study::QualityRow;
use ndarray::Array2;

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

    /// The tables by file name, in the order they are written: `edof.csv`
    /// (with a depth map: the per-layer scores, the planar ones moving to
    /// `edof_planar.csv`, listed first), `regimes.csv`, `optimisation.csv`.
    pub fn csv_files(&self) -> Vec<(&'static str, String)> {
        let planar = self.quality_csv();
        let mut files = Vec::with_capacity(4);
        match self.depth_quality_csv() {
            Some(depth) => {
                files.push(("edof_planar.csv", planar));
                files.push(("edof.csv", depth));
            }
            None => files.push(("edof.csv", planar)),
        }
        files.push(("regimes.csv", self.regimes_csv()));
        files.push(("optimisation.csv", self.search_csv()));
        files
    }

    /// The measured/restored pairs the study shows, as `(base name,
    /// measured, restored)` for `images/<base>_{measured,restored}.png`: per
    /// design `<name>_near`, `<name>_far` and `<name>_worst` (the distance
    /// of lowest PSNR; dropped when it is the far end), then
    /// `<name>_depth_scene` per design with a depth map.
    pub fn image_pairs(&self) -> Vec<(String, &Array2<f64>, &Array2<f64>)> {
        let mut pairs = Vec::new();
        for (c, sc) in self.candidates.iter().zip(&self.scored) {
            let Some(last) = sc.len().checked_sub(1) else {
                continue;
            };
            let worst = sc
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.row.psnr_db.total_cmp(&b.1.row.psnr_db))
                .map_or(0, |x| x.0);
            let mut picks = vec![("near", 0), ("far", last), ("worst", worst)];
            picks.dedup_by_key(|p| p.1);
            for (tag, k) in picks {
                pairs.push((
                    format!("{}_{tag}", c.name),
                    &sc[k].measured,
                    &sc[k].restored,
                ));
            }
        }
        for (c, d) in self
            .candidates
            .iter()
            .zip(self.depth_scores.iter().flatten())
        {
            pairs.push((format!("{}_depth_scene", c.name), &d.measured, &d.restored));
        }
        pairs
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

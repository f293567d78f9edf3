use strata_plants::PlantGenerator;

pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    Vec::new()
}

//! Object categories (docs/FORMATS.md, "Categories"): one enum over the union of the bedroom and living/dining
//! vocabularies, with the per-room-type lists the models and the validator use.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use super::RoomType;

macro_rules! categories {
    ($($variant:ident => $name:literal),* $(,)?) => {
        /// A furniture class. Serialised as its snake_case name (`"double_bed"`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum Category { $($variant),* }

        impl Category {
            /// Every category, in declaration order.
            pub const ALL: &'static [Category] = &[$(Category::$variant),*];

            /// The snake_case name used in files and ops.
            pub fn name(self) -> &'static str {
                match self { $(Category::$variant => $name),* }
            }
        }

        impl FromStr for Category {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($name => Ok(Category::$variant),)*
                    _ => Err(format!("unknown category \"{s}\"")),
                }
            }
        }
    };
}

categories! {
    Armchair => "armchair",
    Bookshelf => "bookshelf",
    Cabinet => "cabinet",
    CeilingLamp => "ceiling_lamp",
    Chair => "chair",
    ChildrenCabinet => "children_cabinet",
    CoffeeTable => "coffee_table",
    Desk => "desk",
    DoubleBed => "double_bed",
    DressingChair => "dressing_chair",
    DressingTable => "dressing_table",
    KidsBed => "kids_bed",
    Nightstand => "nightstand",
    PendantLamp => "pendant_lamp",
    Shelf => "shelf",
    SingleBed => "single_bed",
    Sofa => "sofa",
    Stool => "stool",
    Table => "table",
    TvStand => "tv_stand",
    Wardrobe => "wardrobe",
    ChaiseLongueSofa => "chaise_longue_sofa",
    ChineseChair => "chinese_chair",
    ConsoleTable => "console_table",
    CornerSideTable => "corner_side_table",
    DiningChair => "dining_chair",
    DiningTable => "dining_table",
    LShapedSofa => "l_shaped_sofa",
    LazySofa => "lazy_sofa",
    LoungeChair => "lounge_chair",
    LoveseatSofa => "loveseat_sofa",
    MultiSeatSofa => "multi_seat_sofa",
    RoundEndTable => "round_end_table",
    WineCabinet => "wine_cabinet",
}

use Category::*;

/// The 21 bedroom classes, in the reference code's order (this order is the model's class index).
pub const BEDROOM: &[Category] = &[
    Armchair, Bookshelf, Cabinet, CeilingLamp, Chair, ChildrenCabinet, CoffeeTable, Desk,
    DoubleBed, DressingChair, DressingTable, KidsBed, Nightstand, PendantLamp, Shelf, SingleBed,
    Sofa, Stool, Table, TvStand, Wardrobe,
];

/// The 24 living- and dining-room classes, in the reference code's order.
pub const LIVING_DINING: &[Category] = &[
    Armchair, Bookshelf, Cabinet, CeilingLamp, ChaiseLongueSofa, ChineseChair, CoffeeTable,
    ConsoleTable, CornerSideTable, Desk, DiningChair, DiningTable, LShapedSofa, LazySofa,
    LoungeChair, LoveseatSofa, MultiSeatSofa, PendantLamp, RoundEndTable, Shelf, Stool, TvStand,
    Wardrobe, WineCabinet,
];

impl Category {
    /// Hangs from the ceiling; the relation rules treat lamps as always above what they overlap.
    pub fn is_lamp(self) -> bool {
        matches!(self, CeilingLamp | PendantLamp)
    }

    /// Something one sits on (chairs, stools, armchairs, sofas).
    pub fn is_seat(self) -> bool {
        matches!(
            self,
            Chair | DiningChair | ChineseChair | DressingChair | Stool | Armchair | LoungeChair | Sofa | MultiSeatSofa | LoveseatSofa | LazySofa | ChaiseLongueSofa | LShapedSofa
        )
    }

    /// A sofa of any kind.
    pub fn is_sofa(self) -> bool {
        matches!(self, Sofa | MultiSeatSofa | LoveseatSofa | LazySofa | ChaiseLongueSofa | LShapedSofa)
    }

    /// A bed of any kind.
    pub fn is_bed(self) -> bool {
        matches!(self, DoubleBed | SingleBed | KidsBed)
    }

    /// A table a seat is used at or before (dining, plain, desk, dressing, coffee table).
    pub fn is_table(self) -> bool {
        matches!(self, DiningTable | Table | Desk | DressingTable | CoffeeTable)
    }

    /// A human label: `double_bed` → "double bed".
    pub fn label(self) -> String {
        self.name().replace('_', " ")
    }
}

impl fmt::Display for Category {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl RoomType {
    /// The categories allowed in this room type, in model class order.
    pub fn categories(self) -> &'static [Category] {
        match self {
            RoomType::Bedroom => BEDROOM,
            RoomType::LivingRoom | RoomType::DiningRoom => LIVING_DINING,
        }
    }

    /// The most objects a room of this type may hold (docs/FORMATS.md, "Categories").
    pub fn max_objects(self) -> usize {
        match self {
            RoomType::Bedroom => 12,
            RoomType::LivingRoom | RoomType::DiningRoom => 21,
        }
    }

    pub fn allows(self, c: Category) -> bool {
        self.categories().contains(&c)
    }

    /// The model class index of `c` in this room type, if allowed.
    pub fn class_index(self, c: Category) -> Option<usize> {
        self.categories().iter().position(|&x| x == c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_counts_match_design() {
        for &c in Category::ALL {
            assert_eq!(c.name().parse::<Category>().unwrap(), c);
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{}\"", c.name()));
        }
        assert_eq!(BEDROOM.len(), 21);
        assert_eq!(LIVING_DINING.len(), 24);
        assert!("bed".parse::<Category>().is_err());
        assert!(RoomType::Bedroom.allows(DoubleBed));
        assert!(!RoomType::LivingRoom.allows(DoubleBed));
        assert_eq!(RoomType::Bedroom.class_index(Wardrobe), Some(20));
    }
}

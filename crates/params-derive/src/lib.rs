//! `#[derive(Params)]`: a parameter block written once, on its fields. Re-exported by
//! `strata_core::preset`, where the traits it implements live.
//!
//! ```ignore
//! #[derive(Clone, Params)]
//! #[params(rules = Self::rules)]        // optional: `fn(&Self, &mut dyn Visitor)`, written by hand
//! pub struct FernParams {
//!     /// fronds from the crown
//!     #[param(range = 3..=14, default = 8)]
//!     pub num_pinnae: i64,                      // i64: `integer`
//!     /// length of a grown frond
//!     #[param(range = 0.4..=1.3, default = 0.75, unit = "m")]
//!     pub frond_length: f64,                    // f64: `number`
//!     /// leave out what the terrain hides
//!     #[param(default = true)]
//!     pub cull: bool,                           // bool: `flag`
//!     /// how the camera moves
//!     #[param(choice)]
//!     pub policy: Policy,                       // a `Choice` enum: `choice`
//!     #[param(section)]
//!     pub bark: BarkParams,                     // `section` (an `Option` is listed when set)
//!     #[param(skip)]
//!     pub name: String,                         // not listed
//! }
//! ```
//!
//! The `rules` hook runs after the fields: cross-field rules (`v.rule(...)`), and the rare
//! section only known at run time (a generator's own parameters, found by its name).
//!
//! The doc comment's first paragraph is the parameter's description, the line `strata params`
//! shows (later paragraphs are for readers of the code; `doc = CONST` for one that several blocks
//! share); `when = <condition on self>` lists a parameter only while it means something. The
//! derive generates `Params::visit` (fields in declaration order, then the hook), `Default`
//! (from `default = ...`, else the field type's `Default`; `#[params(no_default)]` for a type
//! with a hand-written `Default` or none), a range constant per number or integer named after
//! the field in capitals (`FernParams::NUM_PINNAE`), and `clamped()`, the block with every
//! number and integer clamped into its range, sections too (`#[param(section, unclamped)]` for
//! a section whose `Params` is written by hand).
//!
//! `#[derive(Choice)]` names a unit-variant enum's variants in snake_case (serde's
//! `rename_all = "snake_case"`) for `Choice::NAMES` and `Choice::name`.

use proc_macro::TokenStream;
use proc_macro2::TokenStream as TokenStream2;
use quote::{format_ident, quote};
use syn::spanned::Spanned;
use syn::{Data, DeriveInput, Expr, Fields, LitStr, Path, Type, parse_macro_input};

#[proc_macro_derive(Params, attributes(param, params))]
pub fn derive_params(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    params(&input).unwrap_or_else(syn::Error::into_compile_error).into()
}

#[proc_macro_derive(Choice)]
pub fn derive_choice(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    choice(&input).unwrap_or_else(syn::Error::into_compile_error).into()
}

/// How a field shows itself to a visitor.
enum Kind {
    /// A real number (`f64`), or one that may be unset (`Option<f64>`, listed when set).
    Number {
        range: Expr,
        optional: bool,
    },
    Integer {
        range: Expr,
        optional: bool,
    },
    Flag,
    Choice,
    /// A nested block; `optional` for an `Option`, listed only when set; `clamp` unless the
    /// block's type has no `clamped` (a hand-written `Params`).
    Section {
        optional: bool,
        clamp: bool,
    },
    Skip,
}

struct Field {
    ident: syn::Ident,
    ty: Type,
    kind: Kind,
    default: Option<Expr>,
    unit: String,
    doc: Expr,
    /// Listed only while this holds (`self.length > 0.0`): a value that means nothing otherwise.
    when: Option<Expr>,
}

struct Options {
    rules: Option<Path>,
    default: bool,
}

fn params(input: &DeriveInput) -> syn::Result<TokenStream2> {
    let name = &input.ident;
    let Data::Struct(data) = &input.data else {
        return Err(syn::Error::new(input.span(), "#[derive(Params)] takes a struct with named fields"));
    };
    let Fields::Named(named) = &data.fields else {
        return Err(syn::Error::new(input.span(), "#[derive(Params)] takes a struct with named fields"));
    };
    let options = struct_options(input)?;
    let fields = named.named.iter().map(field).collect::<syn::Result<Vec<_>>>()?;

    let core = quote!(::strata_core::preset);
    let mut visits = Vec::new();
    let mut consts = Vec::new();
    let mut clamps = Vec::new();
    let mut defaults = Vec::new();
    for f in &fields {
        let ident = &f.ident;
        let key = ident.to_string();
        let (doc, unit) = (&f.doc, &f.unit);
        let range_const = format_ident!("{}", key.to_uppercase());
        let visit_at = visits.len();
        match &f.kind {
            Kind::Number { range, optional } | Kind::Integer { range, optional } => {
                let (ty, method, clamp) = match &f.kind {
                    Kind::Number { .. } => (quote!(f64), quote!(number), quote!(#core::clamp_number)),
                    _ => (quote!(i64), quote!(integer), quote!(#core::clamp_integer)),
                };
                consts.push(quote!(pub const #range_const: ::std::ops::RangeInclusive<#ty> = #range;));
                if *optional {
                    visits.push(quote!(
                        if let Some(value) = self.#ident { v.#method(#key, value, Self::#range_const, #unit, #doc); }
                    ));
                    clamps.push(quote!(#ident: self.#ident.map(|value| #clamp(value, Self::#range_const)),));
                } else {
                    visits.push(quote!(v.#method(#key, self.#ident, Self::#range_const, #unit, #doc);));
                    clamps.push(quote!(#ident: #clamp(self.#ident, Self::#range_const),));
                }
            }
            Kind::Flag => visits.push(quote!(v.flag(#key, self.#ident, #doc);)),
            Kind::Choice => {
                let ty = &f.ty;
                visits.push(quote!(
                    v.choice(#key, #core::Choice::name(&self.#ident), <#ty as #core::Choice>::NAMES, #doc);
                ));
            }
            Kind::Section { optional: false, clamp } => {
                visits.push(quote!(v.section(#key, &self.#ident);));
                if *clamp {
                    clamps.push(quote!(#ident: self.#ident.clamped(),));
                }
            }
            Kind::Section { optional: true, clamp } => {
                visits.push(quote!(if let Some(section) = &self.#ident { v.section(#key, section); }));
                if *clamp {
                    clamps.push(quote!(#ident: self.#ident.as_ref().map(|section| section.clamped()),));
                }
            }
            Kind::Skip => {}
        }
        if let (Some(when), Some(visit)) = (&f.when, visits.get_mut(visit_at)) {
            *visit = quote!(if #when { #visit });
        }
        let value = match (&f.default, &f.kind) {
            (Some(value), _) => quote!(#value),
            (None, Kind::Number { optional: false, .. } | Kind::Integer { optional: false, .. } | Kind::Flag)
                if options.default =>
            {
                return Err(syn::Error::new(ident.span(), "a listed value needs `default = ...`"));
            }
            (None, _) => quote!(::std::default::Default::default()),
        };
        defaults.push(quote!(#ident: #value,));
    }
    let rules = options.rules.map(|path| quote!(#path(self, v);));
    // The fields not clamped (flags, choices, skipped) are copied over.
    let rest = (clamps.len() < fields.len()).then(|| quote!(..::std::clone::Clone::clone(self)));
    let default_impl = options.default.then(|| {
        quote! {
            impl ::std::default::Default for #name {
                fn default() -> Self {
                    #name { #(#defaults)* }
                }
            }
        }
    });
    let (impl_generics, ty_generics, where_clause) = input.generics.split_for_impl();
    Ok(quote! {
        impl #impl_generics #core::Params for #name #ty_generics #where_clause {
            fn visit(&self, v: &mut dyn #core::Visitor) {
                #(#visits)*
                #rules
            }
        }

        #[allow(dead_code)]
        impl #impl_generics #name #ty_generics #where_clause {
            #(#consts)*

            /// These parameters with every number and integer clamped into its range (a NaN to
            /// the lower bound), sections too: what generators build from, so that any input
            /// gives valid geometry while the validator reports what is out of range.
            #[must_use]
            pub fn clamped(&self) -> Self {
                Self { #(#clamps)* #rest }
            }
        }

        #default_impl
    })
}

fn struct_options(input: &DeriveInput) -> syn::Result<Options> {
    let mut options = Options { rules: None, default: true };
    for attr in input.attrs.iter().filter(|a| a.path().is_ident("params")) {
        attr.parse_nested_meta(|meta| {
            if meta.path.is_ident("rules") {
                options.rules = Some(meta.value()?.parse()?);
            } else if meta.path.is_ident("no_default") {
                options.default = false;
            } else {
                return Err(meta.error("expected `rules = path` or `no_default`"));
            }
            Ok(())
        })?;
    }
    Ok(options)
}

fn field(f: &syn::Field) -> syn::Result<Field> {
    let ident = f.ident.clone().expect("named fields");
    let mut range = None;
    let mut default = None;
    let mut unit = String::new();
    let mut doc = None;
    let mut when = None;
    let (mut section, mut choice, mut skip, mut clamp) = (false, false, false, true);
    let mut seen = false;
    for attr in f.attrs.iter().filter(|a| a.path().is_ident("param")) {
        seen = true;
        if matches!(attr.meta, syn::Meta::Path(_)) {
            continue; // a bare `#[param]`: a flag or a field listed by its type alone
        }
        attr.parse_nested_meta(|meta| {
            if meta.path.is_ident("range") {
                range = Some(meta.value()?.parse::<Expr>()?);
            } else if meta.path.is_ident("default") {
                default = Some(meta.value()?.parse::<Expr>()?);
            } else if meta.path.is_ident("unit") {
                unit = meta.value()?.parse::<LitStr>()?.value();
            } else if meta.path.is_ident("doc") {
                doc = Some(meta.value()?.parse::<Expr>()?);
            } else if meta.path.is_ident("when") {
                when = Some(meta.value()?.parse::<Expr>()?);
            } else if meta.path.is_ident("section") {
                section = true;
            } else if meta.path.is_ident("unclamped") {
                clamp = false;
            } else if meta.path.is_ident("choice") {
                choice = true;
            } else if meta.path.is_ident("skip") {
                skip = true;
            } else {
                return Err(meta.error("expected range, default, unit, doc, when, section, unclamped, choice or skip"));
            }
            Ok(())
        })?;
    }
    if !seen {
        return Err(syn::Error::new(ident.span(), "every field of a parameter block needs #[param(...)]"));
    }
    let type_name = last_segment(&f.ty);
    let kind = if skip {
        Kind::Skip
    } else if section {
        Kind::Section { optional: type_name.as_deref() == Some("Option"), clamp }
    } else if choice {
        Kind::Choice
    } else {
        let optional = type_name.as_deref() == Some("Option");
        let value_type = if optional { option_inner(&f.ty) } else { type_name };
        match (value_type.as_deref(), range) {
            (Some("f64"), Some(range)) => Kind::Number { range, optional },
            (Some("i64"), Some(range)) => Kind::Integer { range, optional },
            (Some("bool"), None) if !optional => Kind::Flag,
            _ => {
                return Err(syn::Error::new(
                    f.ty.span(),
                    "a listed field is f64 or i64 (or an Option of one) with `range = ...`, bool, `choice`, `section` or `skip`",
                ));
            }
        }
    };
    let listed = !matches!(kind, Kind::Skip | Kind::Section { .. });
    let doc = match doc {
        Some(shared) => shared,
        None => {
            let text = doc_comment(f);
            if listed && text.is_empty() {
                return Err(syn::Error::new(ident.span(), "a listed parameter needs a doc comment: its description"));
            }
            syn::parse_quote!(#text)
        }
    };
    Ok(Field { ident, ty: f.ty.clone(), kind, default, unit, doc, when })
}

fn last_segment(ty: &Type) -> Option<String> {
    match ty {
        Type::Path(p) => p.path.segments.last().map(|s| s.ident.to_string()),
        _ => None,
    }
}

/// `T` of `Option<T>`, by its last path segment.
fn option_inner(ty: &Type) -> Option<String> {
    let Type::Path(p) = ty else { return None };
    let syn::PathArguments::AngleBracketed(args) = &p.path.segments.last()?.arguments else { return None };
    match args.args.first()? {
        syn::GenericArgument::Type(inner) => last_segment(inner),
        _ => None,
    }
}

/// The doc comment's first paragraph, its lines joined by spaces: the listing's one line.
/// Later paragraphs are for readers of the code.
fn doc_comment(f: &syn::Field) -> String {
    let lines = f.attrs.iter().filter(|a| a.path().is_ident("doc")).filter_map(|a| match &a.meta {
        syn::Meta::NameValue(nv) => match &nv.value {
            Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(s), .. }) => Some(s.value().trim().to_owned()),
            _ => None,
        },
        _ => None,
    });
    lines.take_while(|line| !line.is_empty()).collect::<Vec<_>>().join(" ")
}

fn choice(input: &DeriveInput) -> syn::Result<TokenStream2> {
    let name = &input.ident;
    let Data::Enum(data) = &input.data else {
        return Err(syn::Error::new(input.span(), "#[derive(Choice)] takes an enum of unit variants"));
    };
    let mut names = Vec::new();
    let mut arms = Vec::new();
    for variant in &data.variants {
        if !matches!(variant.fields, Fields::Unit) {
            return Err(syn::Error::new(variant.span(), "#[derive(Choice)] takes an enum of unit variants"));
        }
        let ident = &variant.ident;
        let token = snake_case(&ident.to_string());
        arms.push(quote!(#name::#ident => #token,));
        names.push(token);
    }
    Ok(quote! {
        impl ::strata_core::preset::Choice for #name {
            const NAMES: &'static [&'static str] = &[#(#names),*];
            fn name(&self) -> &'static str {
                match self { #(#arms)* }
            }
        }
    })
}

/// `VeryHighContrast` as serde's `rename_all = "snake_case"` spells it.
fn snake_case(ident: &str) -> String {
    let mut out = String::new();
    for (i, c) in ident.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push('_');
        }
        out.extend(c.to_lowercase());
    }
    out
}
